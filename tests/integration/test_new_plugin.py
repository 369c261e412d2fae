"""``vbench new-plugin``: each kind's skeleton installs into a fresh venv beside vbench,
passes its own conformance test unchanged, and fails it once its component is broken."""

from __future__ import annotations

import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

from vbench._cli.cli import main

#: For each kind, a line of the generated component and how to break it.
BREAKS = {
    "controller": ("return self.params.step_deg", 'return float("nan")'),
    "perturbation": ("return out.astype(np.float32)", "return out.astype(np.float64)"),
    "backend": ("out[~on_sensor] = 0.0", "out[~on_sensor] = 0.25"),
    "texture-set": ("noise.astype(np.float32)", "(2 * noise).astype(np.float32)"),
    "executor": ("on_outcome(run_job(job, reporter))", "run_job(job, reporter)"),
}


def run(*command: str | Path, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([str(part) for part in command], cwd=cwd, capture_output=True,
                          text=True, timeout=600)


@pytest.fixture(scope="module")
def fresh_venv(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A new venv that sees this vbench (and its dependencies) through a .pth file."""
    folder = tmp_path_factory.mktemp("fresh")
    assert run(sys.executable, "-m", "venv", folder / "venv", cwd=folder).returncode == 0
    python = folder / "venv" / "bin" / "python"
    site = run(python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])",
               cwd=folder).stdout.strip()
    host = sysconfig.get_paths()["purelib"]
    (Path(site) / "vbench-host.pth").write_text(f"import site; site.addsitedir({host!r})\n")
    return python


@pytest.mark.slow
@pytest.mark.parametrize("kind", list(BREAKS))
def test_a_new_plugin_installs_and_passes_its_tests_until_broken(
        kind: str, fresh_venv: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    name = f"my-{kind}"
    assert main(["new-plugin", name, "--kind", kind, "--dir", str(tmp_path)]) == 0
    root = tmp_path / f"vbench-{name}"
    assert f"pip install -e '{root}[test]'" in capsys.readouterr().out
    install = run(fresh_venv, "-m", "pip", "install", "--no-deps", "--no-build-isolation",
                  "-e", root, cwd=tmp_path)
    assert install.returncode == 0, install.stdout + install.stderr
    listed = run(fresh_venv, "-m", "vbench", "plugins", cwd=tmp_path)
    assert name in listed.stdout and "failed" not in listed.stdout, listed.stdout
    tests = run(fresh_venv, "-m", "pytest", "-q", "-p", "no:cacheprovider", root / "tests",
                cwd=root)
    assert tests.returncode == 0 and "1 passed" in tests.stdout, tests.stdout + tests.stderr
    source = root / f"vbench_{name.replace('-', '_')}" / "__init__.py"
    good, bad = BREAKS[kind]
    text = source.read_text()
    assert good in text
    source.write_text(text.replace(good, bad))
    broken = run(fresh_venv, "-m", "pytest", "-q", "-p", "no:cacheprovider", root / "tests",
                 cwd=root)
    assert broken.returncode == 1 and "ConformanceError" in broken.stdout, broken.stdout


def test_bad_names_and_existing_folders_are_refused(tmp_path: Path,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["new-plugin", "My Plugin", "--kind", "controller", "--dir",
                 str(tmp_path)]) == 2
    assert "use lower-case letters" in capsys.readouterr().err
    assert main(["new-plugin", "ok", "--kind", "controller", "--dir", str(tmp_path)]) == 0
    assert main(["new-plugin", "ok", "--kind", "controller", "--dir", str(tmp_path)]) == 2
    assert "exists already" in capsys.readouterr().err
