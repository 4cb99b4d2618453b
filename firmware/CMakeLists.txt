# CM-530 firmware: a portable core (core/) over one board boundary (board/board.h), implemented twice.
#   GAIT_TARGET=stm32f103: gait_firmware.elf/.bin/.hex for the CM-530 bootloader, and the emulator's boot
#                          stub; the build prints flash and RAM use and fails over budget.
#   GAIT_TARGET=host:      gait_firmware_core (core + POSIX board, for in-process tests) and gaitfw-posix.
set(GAIT_FW_CORE_SOURCES core/app.c core/bank.c core/monitor.c core/balance.c core/player.c core/gyro.c core/controller.c core/fw.c)
# -Werror: the firmware builds warning-free with both compilers; a new warning is a bug to look at.
set(GAIT_FW_WARNINGS -Wall -Wextra -Wconversion -Wshadow -Wstrict-prototypes -Wmissing-prototypes
    -Wdouble-promotion -Werror)

if(GAIT_TARGET STREQUAL "stm32f103")
  enable_language(ASM)
  set(GAIT_FW_FLASH_BUDGET 32768) # code + constants + .data initialisers (table banks excluded)
  set(GAIT_FW_RAM_BUDGET 8192)    # .data + .bss + the reserved stack; QEMU stm32vldiscovery has 8 KiB
  set(GAIT_FW_BANK_BYTES 16384)   # GT_TABLE_BYTES_MAX

  set(GAIT_TABLE "${CMAKE_SOURCE_DIR}/build/host/gaits/builtin.gtbl" CACHE FILEPATH
      "gait table image compiled into the firmware's flash bank 0")
  if(NOT EXISTS "${GAIT_TABLE}")
    message(FATAL_ERROR
      "GAIT_TABLE: the gait table '${GAIT_TABLE}' does not exist.\n"
      "Build the host tree first (cmake --preset host && cmake --build --preset host writes the default "
      "build/host/gaits/builtin.gtbl), or pass another table with -DGAIT_TABLE=FILE.")
  endif()
  file(SIZE "${GAIT_TABLE}" gait_table_bytes)
  if(gait_table_bytes GREATER GAIT_FW_BANK_BYTES)
    message(FATAL_ERROR "GAIT_TABLE: '${GAIT_TABLE}' is ${gait_table_bytes} bytes, more than a ${GAIT_FW_BANK_BYTES}-byte bank")
  endif()
  option(GAIT_FW_AUTOSTART "walk right after boot instead of waiting for START or a PC command" OFF)
  configure_file(board/stm32f103/gait_table.S.in "${CMAKE_CURRENT_BINARY_DIR}/gait_table.S" @ONLY)
  set_source_files_properties("${CMAKE_CURRENT_BINARY_DIR}/gait_table.S" PROPERTIES OBJECT_DEPENDS "${GAIT_TABLE}")

  set(board_dir "${CMAKE_CURRENT_SOURCE_DIR}/board/stm32f103")
  # board.c on top; the drivers below it; the leaf helpers (gpio, nvic, irq_time, wait, status) last.
  set(board_sources startup.c board.c clock.c uart.c adc.c flash.c gpio.c nvic.c irq_time.c wait.c status.c)
  list(TRANSFORM board_sources PREPEND board/stm32f103/)
  add_executable(gait_firmware
    ${GAIT_FW_CORE_SOURCES} core/main.c robot/bioloid.c
    ${board_sources} "${CMAKE_CURRENT_BINARY_DIR}/gait_table.S")
  set_target_properties(gait_firmware PROPERTIES SUFFIX ".elf" C_EXTENSIONS OFF LINK_DEPENDS "${board_dir}/cm530_app.ld")
  target_include_directories(gait_firmware PRIVATE core board robot "${board_dir}")
  target_link_libraries(gait_firmware PRIVATE gait_shared)
  target_compile_definitions(gait_firmware PRIVATE "GAIT_FW_AUTOSTART=$<BOOL:${GAIT_FW_AUTOSTART}>")
  target_compile_options(gait_firmware PRIVATE $<$<COMPILE_LANGUAGE:C>:${GAIT_FW_WARNINGS}>)
  target_link_options(gait_firmware PRIVATE "-T${board_dir}/cm530_app.ld"
    "-Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/gait_firmware.map" "-Wl,--print-memory-usage")

  # Images for the bootloader. The .bin runs from 0x08003000 through bank 0; gaps are 0xFF, as erased
  # flash reads, so writing them changes nothing.
  set(fw_elf "$<TARGET_FILE:gait_firmware>")
  add_custom_command(OUTPUT gait_firmware.bin gait_firmware.hex
    COMMAND "${CMAKE_OBJCOPY}" -O binary --gap-fill 0xFF "${fw_elf}" gait_firmware.bin
    COMMAND "${CMAKE_OBJCOPY}" -O ihex "${fw_elf}" gait_firmware.hex
    DEPENDS gait_firmware
    COMMENT "gait_firmware.bin, gait_firmware.hex")
  # A separate output, so that a failed budget check fails every later build too (a POST_BUILD step
  # would leave an up-to-date .elf behind and pass the next time).
  add_custom_command(OUTPUT gait_firmware.size.txt
    COMMAND "${CMAKE_COMMAND}" "-DELF=${fw_elf}" "-DSIZE=${CMAKE_SIZE}" "-DNM=${CMAKE_NM}"
            -DFLASH_BUDGET=${GAIT_FW_FLASH_BUDGET} -DRAM_BUDGET=${GAIT_FW_RAM_BUDGET}
            -DBANK_BUDGET=${GAIT_FW_BANK_BYTES} "-DREPORT=gait_firmware.size.txt"
            -P "${CMAKE_CURRENT_SOURCE_DIR}/cmake/firmware_size.cmake"
    DEPENDS gait_firmware "${CMAKE_CURRENT_SOURCE_DIR}/cmake/firmware_size.cmake"
    COMMENT "Checking gait_firmware against its flash and RAM budgets")
  add_custom_target(gait_firmware_images ALL DEPENDS gait_firmware.bin gait_firmware.hex gait_firmware.size.txt)

  # The emulator's stand-in for the ROBOTIS bootloader (tests/firmware runs it in QEMU).
  add_executable(gait_boot_stub board/stm32f103/boot_stub.S)
  set_target_properties(gait_boot_stub PROPERTIES SUFFIX ".elf" LINK_DEPENDS "${board_dir}/boot_stub.ld")
  target_link_options(gait_boot_stub PRIVATE -nostdlib "-T${board_dir}/boot_stub.ld")
  return()
endif()

# Host: the same core on the POSIX board.
add_library(gait_firmware_core STATIC ${GAIT_FW_CORE_SOURCES} board/posix/board_posix.c)
target_include_directories(gait_firmware_core PUBLIC core board board/posix)
target_link_libraries(gait_firmware_core PUBLIC gait_shared)
set_target_properties(gait_firmware_core PROPERTIES C_EXTENSIONS OFF)
target_compile_options(gait_firmware_core PRIVATE ${GAIT_FW_WARNINGS})

# The robot the firmware drives (robot/): what the entry points pass to the core.
add_library(gait_firmware_bioloid STATIC robot/bioloid.c)
target_include_directories(gait_firmware_bioloid PUBLIC robot)
target_link_libraries(gait_firmware_bioloid PUBLIC gait_firmware_core)
set_target_properties(gait_firmware_bioloid PROPERTIES C_EXTENSIONS OFF)
target_compile_options(gait_firmware_bioloid PRIVATE ${GAIT_FW_WARNINGS})

add_executable(gaitfw-posix board/posix/main_posix.c)
target_link_libraries(gaitfw-posix PRIVATE gait_firmware_bioloid)
set_target_properties(gaitfw-posix PROPERTIES C_EXTENSIONS OFF)
target_compile_options(gaitfw-posix PRIVATE ${GAIT_FW_WARNINGS})
