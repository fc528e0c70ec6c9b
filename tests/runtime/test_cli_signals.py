"""A signal while a command is still importing ends it as the signal, even where an extension module turned
the interrupt into another error (numpy's import, interrupted while it imports datetime, fails with an
ImportError): one line, status 128 + the signal's number, no traceback."""

import signal
import subprocess
import sys

import pytest

_HOOK = ("import signal, beetleleg_gen.cli as c\n"
         "c._early_prog = 'python -m beetleleg_gen.sweep'\n"
         "{received}"
         "try:\n"
         "    raise ImportError('PyCapsule_Import could not import module \"datetime\"')\n"
         "except ImportError as e:\n"
         "    c._early_excepthook(type(e), e, e.__traceback__)\n"
         "print('went on')\n")


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_an_error_after_a_signal_while_importing_ends_as_the_signal(sig):
    r = subprocess.run([sys.executable, "-c", _HOOK.format(received=f"c._received = {int(sig)}\n")],
                       capture_output=True, text=True, timeout=60)
    assert (r.returncode, r.stdout) == (128 + sig, "")
    assert r.stderr == f"python -m beetleleg_gen.sweep: interrupted ({sig.name})\n"


def test_an_error_with_no_signal_gets_python_s_own_report():
    r = subprocess.run([sys.executable, "-c", _HOOK.format(received="")], capture_output=True, text=True,
                       timeout=60)
    assert r.returncode == 0 and r.stdout == "went on\n"
    assert "Traceback" in r.stderr and r.stderr.rstrip().endswith('could not import module "datetime"')
