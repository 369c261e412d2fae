"""Build vbench's YARP (``vbench icub install-yarp``): prerequisites, lock, build, check."""

from __future__ import annotations

import fcntl
import os
import shutil
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

from vbench.api import VbenchError
from vbench_icub import yarp_env

#: Debian packages the build needs (compilers and build tools, YARP's dependencies).
APT_PACKAGES = ("build-essential", "cmake", "ninja-build", "swig", "libace-dev",
                "libeigen3-dev")
#: What a finished build must hold, relative to its prefix.
REQUIRED_FILES = ("bin/yarpserver", "bin/yarpdev", "bin/yarp",
                  "lib/python3/site-packages/yarp.py")
REQUIRED_DEVICES = ("fakeMotionControl", "controlBoard_nws_yarp", "remote_controlboard",
                    "fakeFrameGrabber", "frameGrabber_nws_yarp")


class InstallError(VbenchError):
    """The YARP build could not be made."""


Say = Callable[[str], None]


def missing_apt_packages() -> list[str]:
    """The :data:`APT_PACKAGES` that dpkg does not report installed."""
    if shutil.which("dpkg-query") is None:
        return []  # not Debian: the build itself tells what is missing
    missing = []
    for package in APT_PACKAGES:
        result = subprocess.run(["dpkg-query", "-W", "-f=${Status}", package],
                                capture_output=True, text=True, check=False)
        if "install ok installed" not in result.stdout:
            missing.append(package)
    return missing


def ensure_apt_packages(say: Say) -> None:
    """Install the missing build packages when root; otherwise say which command to run."""
    missing = missing_apt_packages()
    if not missing:
        return
    command = ["apt-get", "install", "-y", "--no-install-recommends", *missing]
    if os.geteuid() != 0:
        raise InstallError("YARP's build needs these Debian packages: "
                           f"{' '.join(missing)}; run: sudo apt-get update && "
                           f"sudo {' '.join(command)}")
    say(f"installing Debian packages: {' '.join(missing)}")
    env = dict(os.environ, DEBIAN_FRONTEND="noninteractive")
    for step in (["apt-get", "update", "-qq"], [*command, "-qq"]):
        result = subprocess.run(step, env=env, capture_output=True, text=True, check=False)
        if result.returncode != 0:
            raise InstallError(f"`{' '.join(step)}` failed ({result.returncode}):\n"
                               f"{result.stderr.strip()[-2000:]}")


def check_build(prefix: Path) -> None:
    """Raise :class:`InstallError` naming what a build in ``prefix`` lacks."""
    lacking = [name for name in REQUIRED_FILES if not (prefix / name).is_file()]
    plugins = prefix / "lib" / "yarp"
    for device in REQUIRED_DEVICES:
        if not list(plugins.glob(f"yarp_{device}.so*")):
            lacking.append(f"lib/yarp/yarp_{device}.so")
    if lacking:
        raise InstallError(f"the YARP build in {prefix} lacks: {', '.join(lacking)}")


def install(say: Say, *, force: bool = False, jobs: int | None = None,
            keep_build: bool = False) -> Path:
    """Build YARP into the cache unless a finished build is there; return its prefix."""
    root = yarp_env.cache_root()
    root.mkdir(parents=True, exist_ok=True)
    prefix = yarp_env.prefix_path()
    with open(root / f"{prefix.name}.lock", "w") as lock:
        if not force and yarp_env.is_complete(prefix):
            say(f"YARP {yarp_env.YARP_VERSION} already built in {prefix}")
            return prefix
        try:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            say(f"another install-yarp is building {prefix}: waiting for it")
            fcntl.flock(lock, fcntl.LOCK_EX)
            if not force and yarp_env.is_complete(prefix):
                say(f"YARP {yarp_env.YARP_VERSION} built in {prefix}")
                return prefix
        return _build(say, prefix, root / f"build-{prefix.name}",
                      jobs or os.cpu_count() or 2, keep_build)


def _build(say: Say, prefix: Path, work: Path, jobs: int, keep_build: bool) -> Path:
    ensure_apt_packages(say)
    (prefix / yarp_env.COMPLETE_MARKER).unlink(missing_ok=True)
    say(f"building YARP {yarp_env.YARP_VERSION} into {prefix} (work folder {work})")
    start = time.monotonic()
    script = yarp_env.RECIPE_DIR / "build_yarp.sh"
    result = subprocess.run(["bash", str(script), str(prefix), str(work), sys.executable,
                             str(jobs)], check=False)
    if result.returncode != 0:
        raise InstallError(f"{script} failed ({result.returncode}); its logs are in {work}")
    check_build(prefix)
    (prefix / yarp_env.COMPLETE_MARKER).write_text(
        f"YARP {yarp_env.YARP_VERSION}, recipe {prefix.name}, "
        f"built in {time.monotonic() - start:.0f} s\n")
    if not keep_build:
        shutil.rmtree(work, ignore_errors=True)
    say(f"YARP {yarp_env.YARP_VERSION} ready in {prefix} ({time.monotonic() - start:.0f} s)")
    return prefix
