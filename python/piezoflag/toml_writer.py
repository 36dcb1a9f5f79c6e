"""A small TOML writer for case and sweep files: nested dicts of scalars, arrays, tables
and arrays of tables (e.g. [[body]]). Python's tomllib only reads.

Strings are written as TOML basic strings in UTF-8: every character as itself except the
quote, the backslash and the control characters (escaped); write_toml writes the file as
UTF-8, as TOML files are, whatever the locale."""
import math
import os
import re

_BARE = re.compile(r"^[A-Za-z0-9_-]+$")
_ESCAPES = {'"': '\\"', "\\": "\\\\", "\b": "\\b", "\t": "\\t", "\n": "\\n",
            "\f": "\\f", "\r": "\\r"}
# What a basic string may not hold as itself: the quote, the backslash, U+0000..U+001F and
# U+007F; and surrogates, which are no characters (UTF-8 cannot encode them).
_SPECIAL = re.compile(r'["\\\x00-\x1f\x7f\ud800-\udfff]')


def _escape(m):
    c = m.group()
    if c in _ESCAPES:
        return _ESCAPES[c]
    if "\ud800" <= c <= "\udfff":
        raise ValueError(f"cannot write a lone surrogate (U+{ord(c):04X}) in a TOML string")
    return f"\\u{ord(c):04X}"


def _string(s):
    """s as a TOML basic string (UTF-8 text; no JSON \\uD83D-style surrogate escapes)."""
    return '"' + _SPECIAL.sub(_escape, s) + '"'


def _key(k):
    k = str(k)
    return k if _BARE.match(k) else _string(k)


def _value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return _string(v)
    if isinstance(v, dict):
        return "{" + ", ".join(f"{_key(k)} = {_value(x)}" for k, x in v.items()) + "}"
    if hasattr(v, "tolist"):  # numpy scalars and arrays
        return _value(v.tolist())
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    raise TypeError(f"cannot write {type(v).__name__} {v!r} as TOML")


def _is_table_array(v):
    return isinstance(v, (list, tuple)) and len(v) > 0 and all(isinstance(x, dict) for x in v)


def _table(d, prefix, out):
    plain = [(k, v) for k, v in d.items() if not isinstance(v, dict) and not _is_table_array(v)]
    for k, v in plain:
        out.append(f"{_key(k)} = {_value(v)}")
    for k, v in d.items():
        name = prefix + [_key(k)]
        if isinstance(v, dict):
            out.append("")
            out.append(f"[{'.'.join(name)}]")
            _table(v, name, out)
        elif _is_table_array(v):
            for item in v:
                out.append("")
                out.append(f"[[{'.'.join(name)}]]")
                _table(item, name, out)


def dumps_toml(d):
    """TOML text of the dict `d` (a str; write it as UTF-8, or use write_toml)."""
    out = []
    _table(d, [], out)
    return "\n".join(out).lstrip("\n") + "\n"


def write_toml(path, d):
    """Writes the dict `d` as TOML to `path`, in UTF-8; returns the path."""
    path = os.fspath(path)
    with open(path, "w", encoding="utf-8", newline="\n") as fh:
        fh.write(dumps_toml(d))
    return path
