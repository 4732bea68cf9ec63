"""usvuav-example-law: an outside ship law for usvuav (``law.PdShipController``, registered as
``example_pd``) and its scheme, ``example_pd.yaml`` (``scheme_file``)."""

from __future__ import annotations

from pathlib import Path

__version__ = "0.1.0"


def scheme_file() -> Path:
    """The path of the scheme file ``example_pd.yaml`` (the entry point of group usvuav.scheme)."""
    return Path(__file__).with_name("example_pd.yaml")
