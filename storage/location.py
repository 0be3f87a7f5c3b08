"""Where the artifact store is: a DuckDB file (the default) or a PostgreSQL URL, and how to name it safely.

``$VIDEO2BT_DB`` (or ``--db``) takes either. A URL's password never reaches a message, a log or the store:
every place that names a PostgreSQL store names it through :func:`mask_url`.
"""

from __future__ import annotations

import os
import re
from pathlib import Path
from urllib.parse import unquote, urlsplit

from storage.paths import data_dir

POSTGRES_SCHEMES = ("postgresql", "postgres")
"""URL schemes that mean a PostgreSQL store (libpq's own two)."""


def is_postgres_url(value: str | Path | None) -> bool:
    """True for ``postgresql://…`` or ``postgres://…``."""
    return isinstance(value, str) and value.split("://", 1)[0].lower() in POSTGRES_SCHEMES and "://" in value


def store_location() -> str | Path:
    """The artifact store: ``$VIDEO2BT_DB`` (a file or a PostgreSQL URL) or ``<data_dir>/video2bt.duckdb``."""
    explicit = os.environ.get("VIDEO2BT_DB")
    if not explicit:
        return data_dir() / "video2bt.duckdb"
    return explicit if is_postgres_url(explicit) else Path(explicit)


def url_password(url: str) -> str | None:
    """The password in a PostgreSQL URL (``user:password@``, or ``?password=…``), or None."""
    parts = urlsplit(url)
    if parts.password:
        return unquote(parts.password)
    found = re.search(r"(?:^|&)password=([^&]*)", parts.query)
    return unquote(found.group(1)) if found else None


def mask_url(url: str) -> str:
    """The URL with its password replaced by ``***`` (in the user part and in the query)."""
    masked = re.sub(r"(://[^/:@]*:)[^@/]*@", r"\1***@", url, count=1)
    return re.sub(r"((?:\?|&)password=)[^&]*", r"\1***", masked)


def scrub(text: str, url: str) -> str:
    """``text`` with the URL masked and its password, wherever else it appears (a driver's message), masked."""
    text = text.replace(url, mask_url(url))
    password = url_password(url)
    return text.replace(password, "***") if password else text
