"""A diskcache Disk that stores JSON only, so the job queue never unpickles.

diskcache's default Disk pickles any key or value that is not a plain str, int,
float or bytes, and unpickles whatever it finds in the store: whoever can write
the store's files would run code in the app, every worker and `selfcause jobs`.
Here keys must be strings and values are JSON text; a row that holds anything
else (a pickle planted in the file, a store written by an older selfcause) is
refused with :class:`StoreValueError` and never decoded.
"""

from __future__ import annotations

import json

import diskcache
from diskcache.core import MODE_RAW, MODE_TEXT, UNKNOWN


class StoreValueError(ValueError):
    """A row of the store that is not JSON (one line, for the user)."""


class JSONOnlyDisk(diskcache.Disk):
    """Keys: str, stored as text. Values: JSON text (no NaN). Anything else is refused both ways."""

    def put(self, key):
        if type(key) is not str:
            raise TypeError(f"job store keys are strings, got {type(key).__name__}")
        return key, True

    def get(self, key, raw):
        if not raw or type(key) is not str:
            raise StoreValueError("the job store holds a key that is not JSON text (a pickle?); "
                                  "refusing to decode it")
        return key

    def store(self, value, read, key=UNKNOWN):
        if read:
            raise TypeError("the job store keeps JSON values, not files")
        text = json.dumps(value, allow_nan=False, separators=(",", ":"))
        return super().store(text, False, key=key)

    def fetch(self, mode, filename, value, read):
        if mode not in (MODE_RAW, MODE_TEXT) or (mode == MODE_RAW and type(value) is not str):
            raise StoreValueError("the job store holds a value that is not JSON text (a pickle?); "
                                  "refusing to decode it")
        text = super().fetch(mode, filename, value, read)
        try:
            return json.loads(text)
        except ValueError as exc:
            raise StoreValueError(f"the job store holds a value that is not JSON ({exc})") from None
