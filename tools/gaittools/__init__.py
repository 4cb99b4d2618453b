"""gaittools: the PC side of the Bioloid gait project.

The package talks to the robot's CM-530 controller over a serial port. It is layered as esptool is
(see ../shared/STYLE.md §3) so that each layer can be tested without the ones above it:

1. the wire: ``bootloader.BootloaderLink`` (bytes and text tokens on a pyserial port) and, for the
   servo bus, the real ``dynamixel_sdk`` package wrapped in ``dxl.Bus``;
2. target constants: ``cm530`` (memory map, bootloader texts, baud rates, timeouts), ``protocol`` (the
   controller protocol's addresses, commands and codes, read from the firmware headers) and ``project``
   (the checkout: version, header and program paths);
3. typed command functions that take the connection first: ``bootloader.enter/load/go/flash``,
   ``dxl.scan/read_status/sync_write_goal_positions``, ``table.read_table_info``,
   ``controller.command/read_status/upload/wait_for_state``, ``sim.VirtualRobot``;
4. the command line: ``cli`` (``tools/gaittool``), the only place that turns ``GaitToolError`` and
   pySerial errors into messages and exit codes.
"""

from . import project
from .errors import GaitToolError

__all__ = ["GaitToolError"]
#: The project version, from the top CMakeLists.txt (project.version), as gaitc is built with.
__version__ = project.version()
