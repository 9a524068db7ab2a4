"""Renamed arguments: the old name is accepted, with a DeprecationWarning, for one release."""
import warnings

__all__ = ["renamed"]


def renamed(where, old, old_value, new, new_value):
    """``new_value``, or ``old_value`` (with a DeprecationWarning) when the caller still passes ``old=``.

    ``old_value`` is None when the old name was not given.
    """
    if old_value is None:
        return new_value
    warnings.warn(f"{where}: '{old}=' is deprecated and will be removed in the next release; use '{new}='",
                  DeprecationWarning, stacklevel=3)
    return old_value
