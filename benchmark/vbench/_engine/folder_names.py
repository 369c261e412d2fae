"""Names that become folders and files (scenario names, controller labels): checked so
that none climbs out of the results folder (``../``) or starts at the root (``/x``)."""

from __future__ import annotations

import re
from typing import Annotated

from pydantic import AfterValidator

NAME_PATTERN = r"^[A-Za-z0-9][A-Za-z0-9_.+=,-]*$"


def folder_name(value: str) -> str:
    """``value`` if it is safe as one path segment; else a ValueError saying why."""
    if value.startswith("/") or value.startswith("\\"):
        raise ValueError(f"{value!r} is an absolute path; a name becomes a folder under the "
                         f"results folder, so it must be a plain name")
    if ".." in value.split("/") or value.startswith(".."):
        raise ValueError(f"{value!r} climbs out of its folder ('..'); a name becomes a folder "
                         f"under the results folder, so it must be a plain name")
    if not re.match(NAME_PATTERN, value):
        raise ValueError(f"{value!r}: use letters, digits and _.+=,- (starting with a letter "
                         f"or digit); a name becomes a folder under the results folder")
    return value


#: A scenario name or controller label: one safe path segment.
FolderName = Annotated[str, AfterValidator(folder_name)]
