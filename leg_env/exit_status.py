"""Exit statuses of legjump's processes on a signal (``legjump``, the emulator run as a module):
128 + the signal's number, the shell's convention, so that a caller tells a Ctrl-C (130) from a
SIGTERM (143)."""

import signal

EXIT_SIGINT = 128 + signal.SIGINT
EXIT_SIGTERM = 128 + signal.SIGTERM
