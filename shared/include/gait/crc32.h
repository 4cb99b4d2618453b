/* CRC-32 as in IEEE 802.3 / zlib: reflected polynomial 0xEDB88320, initial value and final XOR
 * 0xFFFFFFFF. zlib.crc32() in Python computes the same value, which the tests use as a second route. */
#ifndef GAIT_CRC32_H
#define GAIT_CRC32_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define GAIT_CRC32_INIT 0xFFFFFFFFu

/* Folds bytes into a running, not yet finalised CRC; start from GAIT_CRC32_INIT. */
uint32_t gait_crc32_update(uint32_t crc, const void *bytes, size_t count);
/* Final XOR: turns a running CRC into the CRC-32 value. */
uint32_t gait_crc32_final(uint32_t crc);
/* CRC-32 of one buffer. */
uint32_t gait_crc32(const void *bytes, size_t count);

#ifdef __cplusplus
}
#endif
#endif
