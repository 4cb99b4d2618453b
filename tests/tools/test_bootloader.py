"""The CM-530 bootloader client against the bootloader emulator, and its image checks."""

from __future__ import annotations

import struct
import time
from pathlib import Path

import pytest
from bootloader_emulator import BootloaderEmulator, State
from conftest import REPO, make_app_image

from gaittools import GaitToolError, bootloader, cm530

#: The emulated user presses reset this long after the flasher starts sending '#'.
RESET_DELAY_S = 0.2
#: Enough for the emulator to notice GO after the client has written it.
GO_WAIT_S = 2.0
SHORT_ENTER_TIMEOUT_S = 0.3


def _flash(emu: BootloaderEmulator, data: bytes, **kwargs: object) -> bootloader.LoadResult:
    with bootloader.open_link(emu.port) as link:
        return bootloader.flash(link, bootloader.check_app_image(data, "app.bin"), **kwargs)


def test_flash_delivers_the_image_byte_for_byte(app_image: bytes) -> None:
    """The bootloader receives exactly the .bin, the printed checksum verifies, and GO follows."""
    progress: list[tuple[int, int]] = []
    with BootloaderEmulator(reset_delay_s=RESET_DELAY_S) as emu:
        result = _flash(emu, app_image, progress=lambda sent, total: progress.append((sent, total)))
        assert emu.go_received.wait(GO_WAIT_S)
    assert emu.images == [app_image]
    assert result.checksum_verified and result.bytes_sent == len(app_image)
    assert emu.hashes_seen > 0
    assert progress[-1] == (len(app_image), len(app_image))
    assert [sent for sent, _ in progress] == sorted(sent for sent, _ in progress)


def test_bytesum_option_appends_the_low_byte_of_the_sum(app_image: bytes) -> None:
    """--bytesum sends one trailing byte, sum & 0xFF, and nothing else changes."""
    with BootloaderEmulator() as emu:
        result = _flash(emu, app_image, append_bytesum=True)
        assert emu.go_received.wait(GO_WAIT_S)
    assert emu.image == app_image + bytes([sum(app_image) & cm530.BYTESUM_MASK])
    assert result.checksum_verified


def test_bytesum_is_off_by_default(app_image: bytes) -> None:
    """By default no ByteSum byte is sent, as in the working Daniil-Budnik loader."""
    with BootloaderEmulator() as emu:
        _flash(emu, app_image)
    assert emu.image is not None and len(emu.image) == len(app_image)


def test_checksum_mismatch_stops_before_go(app_image: bytes) -> None:
    """A wrong printed checksum raises, naming the port and the next step, and GO is never sent."""
    wrong = (sum(app_image) + 1) & cm530.BYTESUM_MASK
    with BootloaderEmulator(checksum_line=lambda image: f"Checksum: {wrong:02X}") as emu:
        with pytest.raises(GaitToolError, match="corrupted") as failure:
            _flash(emu, app_image)
        assert not emu.go_received.wait(RESET_DELAY_S)
    message = str(failure.value)
    assert message.startswith(emu.port) and "--no-verify-checksum" in message


def test_no_verify_checksum_goes_on_after_a_mismatch(app_image: bytes) -> None:
    """verify_checksum=False accepts a differently computed checksum and still starts the program."""
    with BootloaderEmulator(checksum_line=lambda image: "Checksum: 0000") as emu:
        result = _flash(emu, app_image, verify_checksum=False)
        assert emu.go_received.wait(GO_WAIT_S)
    assert not result.checksum_verified


def test_unparseable_checksum_is_reported_not_guessed(app_image: bytes) -> None:
    """A 'Checksum:' line without a number is reported as not verified, never as verified."""
    notes: list[str] = []
    with BootloaderEmulator(checksum_line=lambda image: "Checksum: OK") as emu:
        result = _flash(emu, app_image, log=notes.append)
        assert emu.go_received.wait(GO_WAIT_S)
    assert not result.checksum_verified
    assert any("no checksum to verify" in note for note in notes)


def test_unexpected_banner_still_loads(app_image: bytes) -> None:
    """The banner's wording is unconfirmed, so another one is noted but does not stop the load."""
    notes: list[str] = []
    with BootloaderEmulator(banner="CM-530 BOOT v2") as emu:
        _flash(emu, app_image, log=notes.append)
    assert emu.image == app_image
    assert any("not the expected banner" in note for note in notes)


def test_banner_fields_are_parsed() -> None:
    """enter() returns the bootloader's name and version from the documented banner."""
    with BootloaderEmulator() as emu, bootloader.open_link(emu.port) as link:
        info = bootloader.enter(link, SHORT_ENTER_TIMEOUT_S * 10)
    assert (info.name, info.version) == ("CM-530", "1.00")


def test_silent_board_times_out_with_a_reset_hint() -> None:
    """No answer to '#' ends in a bounded wait and an error telling the user to reset the board."""
    with BootloaderEmulator(silent=True) as emu, bootloader.open_link(emu.port) as link:
        with pytest.raises(GaitToolError, match="power-cycle or press reset") as failure:
            bootloader.enter(link, SHORT_ENTER_TIMEOUT_S)
    assert str(failure.value).startswith(emu.port)


def test_load_without_ready_names_the_missing_token(app_image: bytes,
                                                    monkeypatch: pytest.MonkeyPatch) -> None:
    """A bootloader that ignores L fails with an error quoting 'Ready..', and no image is sent."""
    monkeypatch.setattr(cm530, "READY_TIMEOUT_S", SHORT_ENTER_TIMEOUT_S)
    with BootloaderEmulator(answer_load=False) as emu:
        with pytest.raises(GaitToolError, match=r"'Ready\.\.'"):
            _flash(emu, app_image)
    assert emu.commands == ["L"] and emu.images == []


def test_emulated_board_without_hash_starts_the_application() -> None:
    """The emulator models the reset window: with no '#' the board runs its application."""
    with BootloaderEmulator(hash_window_s=SHORT_ENTER_TIMEOUT_S) as emu:
        bootloader.open_link(emu.port).close()
        end = time.monotonic() + SHORT_ENTER_TIMEOUT_S * 5
        while emu.state is not State.APPLICATION and time.monotonic() < end:
            time.sleep(cm530.READ_POLL_S)
    assert emu.state is State.APPLICATION


# --- image checks -----------------------------------------------------------------------------------

BAD_IMAGES = {
    "stack pointer in flash": (make_app_image(initial_sp=cm530.APP_BASE), "initial stack pointer"),
    "stack pointer above SRAM": (make_app_image(initial_sp=cm530.SRAM_END + 4), "outside SRAM"),
    "even reset vector": (make_app_image(reset_vector=cm530.APP_BASE + 0x200), "not a Thumb address"),
    "linked without bootloader": (make_app_image(reset_vector=cm530.FLASH_BASE + 0x201),
                                  "outside the application flash"),
    "truncated image": (make_app_image(size=1024, reset_vector=cm530.APP_BASE + 0x1001), "truncated"),
    "Intel HEX": (b":020000040800F2\n", "Intel HEX"),
    "ELF": (cm530.ELF_MAGIC + bytes(60), "ELF file"),
    "empty": (b"", "empty file"),
    "too short": (struct.pack("<I", cm530.SRAM_END), "too short"),
}


@pytest.mark.parametrize("case", sorted(BAD_IMAGES))
def test_implausible_images_are_refused(case: str) -> None:
    """Anything but an app linked for 0x08003000 is refused with one line naming the file."""
    data, phrase = BAD_IMAGES[case]
    with pytest.raises(GaitToolError) as failure:
        bootloader.check_app_image(data, "bad.bin")
    message = str(failure.value)
    assert message.startswith("bad.bin: ") and phrase in message and "\n" not in message


def test_top_of_sram_is_a_valid_initial_stack_pointer() -> None:
    """SP = 0x20010000 (the linker's _estack, one past the end of SRAM) is accepted."""
    image = bootloader.check_app_image(make_app_image(initial_sp=cm530.SRAM_END), "ok.bin")
    assert image.initial_sp == cm530.SRAM_END


@pytest.mark.parametrize("text, expected", [
    ("Checksum: 9F", (0x9F, 2)),
    ("\r\nChecksum:0x1a2b\r\n", (0x1A2B, 4)),
    ("Checksum: OK", None),
    ("Checksum: Done", None),
    ("Checksum:", None),
])
def test_checksum_report_is_parsed_defensively(text: str, expected: object) -> None:
    """Only a plain or 0x-prefixed hex number after 'Checksum:' counts as a checksum."""
    assert bootloader.parse_checksum(text) == expected


def test_checksum_compares_at_the_printed_width() -> None:
    """Two printed digits are compared with the low byte of the sum, four with the low 16 bits."""
    total = 0x12345
    assert bootloader.checksum_matches((0x45, 2), [total])
    assert bootloader.checksum_matches((0x2345, 4), [total])
    assert not bootloader.checksum_matches((0x2345, 2), [total])


# --- the real firmware, when the firmware tree has been built -----------------------------------------

FIRMWARE_BUILD = REPO / "build" / "firmware"


def _firmware_bins() -> list[Path]:
    """The .bin files the firmware tree wrote, without CMake's own probe files (CMakeFiles/)."""
    if not FIRMWARE_BUILD.is_dir():
        return []
    return sorted(p for p in FIRMWARE_BUILD.glob("**/*.bin") if "CMakeFiles" not in p.parts)


def test_built_firmware_passes_the_image_checks_and_flashes() -> None:
    """The firmware build's .bin is accepted (linked for 0x08003000) and arrives intact."""
    bins = _firmware_bins()
    if not bins:
        pytest.skip(f"no firmware .bin under {FIRMWARE_BUILD} (tools/run test builds it); the "
                    "synthetic image above covers the transfer")
    for path in bins:
        image = bootloader.read_app_image(path)
        with BootloaderEmulator() as emu, bootloader.open_link(emu.port) as link:
            bootloader.flash(link, image)
        assert emu.image == image.data, path
