"""Reading the CSV files of measured data: the lines that hold data, each with its number."""

from __future__ import annotations

import csv
from pathlib import Path


def data_lines(path: Path, what: str):
    """The lines of the CSV file ``path`` that hold data: yields (line number, stripped fields).

    Blank lines and lines whose first field starts with ``#`` are skipped. A missing or
    unreadable file is a ValueError naming ``what`` file it is and the path.
    """
    try:
        text = path.read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise ValueError(f"{what} file {str(path)!r} does not exist") from None
    except (OSError, UnicodeDecodeError) as error:
        raise ValueError(f"{what} file {str(path)!r} cannot be read: {error}") from None
    for number, row in enumerate(csv.reader(text.splitlines()), start=1):
        fields = [item.strip() for item in row]
        if fields and any(fields) and not fields[0].startswith("#"):
            yield number, fields
