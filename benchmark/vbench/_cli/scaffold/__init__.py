"""``vbench new-plugin``: a pip-installable package skeleton of one component, with a test
that runs the conformance kit on it."""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from string import Template

from vbench.errors import VbenchError

HERE = Path(__file__).parent
NAME_PATTERN = re.compile(r"^[a-z][a-z0-9]*(?:[-_][a-z0-9]+)*$")


@dataclass(frozen=True)
class KindTemplate:
    """How one kind of component is scaffolded."""

    template: str
    text: str
    check: str
    summary: str


KINDS: dict[str, KindTemplate] = {
    "controller": KindTemplate("controller.py.tmpl", "controller", "check_controller",
                               "moves the eyes by a constant step"),
    "perturbation": KindTemplate("perturbation.py.tmpl", "perturbation", "check_perturbation",
                                 "a contrast change of the right camera"),
    "backend": KindTemplate("backend.py.tmpl", "backend", "check_backend",
                            "a textured plane seen by two pinhole eyes, in numpy"),
    "texture-set": KindTemplate("texture-set.py.tmpl", "texture set", "check_texture_set",
                                "smoothed noise textures"),
    "executor": KindTemplate("executor.py.tmpl", "executor", "check_executor",
                             "runs the jobs one after another"),
}


def new_plugin(name: str, kind: str, directory: Path) -> Path:
    """Write the package ``vbench-NAME`` into ``directory``; return its folder."""
    if not NAME_PATTERN.match(name):
        raise VbenchError(f"plugin name {name!r}: use lower-case letters and digits, words "
                          f"joined by '-' or '_' (e.g. 'my-controller')")
    if kind not in KINDS:
        raise VbenchError(f"unknown kind {kind!r} (one of {', '.join(KINDS)})")
    spec = KINDS[kind]
    identifier = name.replace("-", "_")
    module = f"vbench_{identifier}"
    values = {"name": name, "module": module, "identifier": identifier,
              "Class": "".join(part.capitalize() for part in re.split(r"[-_]", name)),
              "kind_text": spec.text, "check": spec.check, "summary": spec.summary}
    root = directory / f"vbench-{name}"
    if root.exists():
        raise VbenchError(f"{root} exists already: choose another name or --dir")
    files = {root / "pyproject.toml": "pyproject.toml.tmpl", root / "README.md": "README.md.tmpl",
             root / module / "__init__.py": spec.template,
             root / "tests" / f"test_{identifier}.py": "test.py.tmpl"}
    try:
        for path, template in files.items():
            path.parent.mkdir(parents=True, exist_ok=True)
            text = Template((HERE / template).read_text(encoding="utf-8")).substitute(values)
            path.write_text(text, encoding="utf-8")
    except OSError as exc:
        raise VbenchError(f"{root}: cannot write the plugin ({exc})") from None
    return root
