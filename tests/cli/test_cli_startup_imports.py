"""Start-up stays light: loading every plugin imports no mesh library (producedem.lazy)."""

import subprocess
import sys

import pytest

from producedem import lazy


def test_loading_all_plugins_does_not_import_trimesh():
    # A fresh interpreter: the test process itself has trimesh imported by other tests.
    code = ("import sys\n"
            "import producedem.cli.main\n"
            "from producedem.registry.manager import get_registry\n"
            "reg = get_registry()\n"
            "import producedem.scenarios.settling_box\n"
            "print(sorted(m for m in ('trimesh', 'scipy.spatial', 'scipy.ndimage') "
            "if m in sys.modules))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, timeout=120)
    assert out.stdout.strip() == "[]", out.stdout + out.stderr


def test_lazy_module_imports_on_first_attribute():
    m = lazy.module("json")
    assert "not imported yet" in repr(m)
    assert m.dumps([1]) == "[1]"
    assert "imported" in repr(m) and "not" not in repr(m)
    with pytest.raises(ModuleNotFoundError):
        lazy.module("producedem_no_such_module").anything
