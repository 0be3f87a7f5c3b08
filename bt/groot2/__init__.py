"""Watch a running py_trees tree live in Groot2: BT.CPP's Groot2 protocol, served from Python.

:mod:`~bt.groot2.protocol` is the wire format, :mod:`~bt.groot2.uids` the published tree (our BT.CPP
export with ``_uid`` and ``_fullpath``), :mod:`~bt.groot2.hooks` breakpoints and overrides, and
:mod:`~bt.groot2.publisher` the ZeroMQ server the executor feeds.
"""

from bt.groot2.protocol import Groot2Error
from bt.groot2.publisher import DEFAULT_PORT, Groot2Publisher, parse_address
from bt.groot2.uids import Published, publish

__all__ = ["DEFAULT_PORT", "Groot2Error", "Groot2Publisher", "Published", "parse_address", "publish"]
