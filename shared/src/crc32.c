#include "gait/crc32.h"


/* crc32_nibble[n] is n shifted through the reflected polynomial 0xEDB88320 four times.
 * Nibble-wise table: 64 bytes of flash instead of 1 KiB, two lookups per byte. */
static const uint32_t crc32_nibble[16] = {
  0x00000000u, 0x1DB71064u, 0x3B6E20C8u, 0x26D930ACu, 0x76DC4190u, 0x6B6B51F4u, 0x4DB26158u, 0x5005713Cu,
  0xEDB88320u, 0xF00F9344u, 0xD6D6A3E8u, 0xCB61B38Cu, 0x9B64C2B0u, 0x86D3D2D4u, 0xA00AE278u, 0xBDBDF21Cu,
};

uint32_t gait_crc32_update(uint32_t crc, const void *bytes, size_t count) {
  const uint8_t *p = (const uint8_t *)bytes;
  for (size_t i = 0; i < count; ++i) {
    crc ^= p[i];
    crc = (crc >> 4) ^ crc32_nibble[crc & 0x0Fu];
    crc = (crc >> 4) ^ crc32_nibble[crc & 0x0Fu];
  }
  return crc;
}

uint32_t gait_crc32_final(uint32_t crc) { return crc ^ 0xFFFFFFFFu; }

uint32_t gait_crc32(const void *bytes, size_t count) {
  return gait_crc32_final(gait_crc32_update(GAIT_CRC32_INIT, bytes, count));
}
