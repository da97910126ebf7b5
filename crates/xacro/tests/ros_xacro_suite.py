"""ros/xacro's own test file run against `loadplan xacro`: its helpers `quick_xacro` and
`run_xacro` call the command instead of xacro's Python functions.

The suite comes with xacro's source package (not in this repository):

    python3 -m venv /tmp/xacroenv && /tmp/xacroenv/bin/pip install pyyaml xacro==2.2.0
    /tmp/xacroenv/bin/pip download --no-deps --no-binary :all: xacro==2.2.0 -d /tmp/xacrosrc
    tar xzf /tmp/xacrosrc/xacro-2.2.0.tar.gz -C /tmp/xacrosrc
    /tmp/xacroenv/bin/python crates/xacro/tests/ros_xacro_suite.py \
        /tmp/xacrosrc/xacro-2.2.0 target/debug/loadplan

`$(find xacro)` finds the source package (a folder named `xacro` is linked to it). A
failed expansion raises xacro's exception with loadplan's message (the text before its
location lines), as xacro's tests read the message.
"""
import os
import subprocess
import sys
import tempfile
import unittest
import xml.dom.minidom

SOURCE, LOADPLAN = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
PACKAGES = tempfile.mkdtemp()
os.symlink(SOURCE, os.path.join(PACKAGES, 'xacro'))
sys.path.insert(0, os.path.join(SOURCE, 'test'))
os.chdir(os.path.join(SOURCE, 'test'))
import xacro  # noqa: E402
import test_xacro  # noqa: E402


def run(path, cli):
    p = subprocess.run([LOADPLAN, 'xacro', path, *(cli or []), '--package-path', PACKAGES],
                       capture_output=True, text=True)
    sys.stderr.write(p.stderr)
    if p.returncode != 0:
        raise xacro.XacroException(p.stderr.removeprefix('error: ').split('\n  at ')[0])
    return xml.dom.minidom.parseString(p.stdout.encode())


def quick_xacro(self, src, cli=None, **kwargs):
    if hasattr(src, 'read'):
        return run(src.name, cli)
    fd, path = tempfile.mkstemp(suffix='.xacro', dir='.')
    with os.fdopen(fd, 'w') as f:
        f.write(src)
    try:
        return run(path, cli)
    finally:
        os.remove(path)


def run_xacro(self, input_path, *args):
    subprocess.call([LOADPLAN, 'xacro', input_path, *args])


test_xacro.TestXacroBase.quick_xacro = quick_xacro
test_xacro.TestXacroBase.run_xacro = run_xacro
suite = unittest.defaultTestLoader.loadTestsFromModule(test_xacro)
result = unittest.TextTestRunner(verbosity=2, stream=sys.stdout).run(suite)
sys.exit(0 if result.wasSuccessful() else 1)
