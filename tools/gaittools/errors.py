"""The one domain exception of gaittools."""


class GaitToolError(Exception):
    """A failure caused by the board, the servos or an input file, not by a bug in gaittools.

    Why one class: the command line maps exactly this to ``gaittool: error: ...`` with exit code 2,
    while anything else is a bug and keeps its traceback. Every message names the port or file
    concerned and ends with the next step the user can take, so it is complete on one line.
    """


class RobotSilent(GaitToolError):
    """The controller did not answer (no status packet): exit code ``EXIT_SILENT`` of the command line."""


class RobotRefused(GaitToolError):
    """The controller answered with an error bit, or stayed in a state the command could not use: exit
    code ``EXIT_REFUSED``."""
