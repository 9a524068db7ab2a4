"""Renamed arguments: the old name is accepted, with a DeprecationWarning, for one release."""
import warnings

__all__ = ["renamed", "moved"]


def renamed(where, old, old_value, new, new_value):
    """``new_value``, or ``old_value`` (with a DeprecationWarning) when the caller still passes ``old=``.

    ``old_value`` is None when the old name was not given.
    """
    if old_value is None:
        return new_value
    warnings.warn(f"{where}: '{old}=' is deprecated and will be removed in the next release; use '{new}='",
                  DeprecationWarning, stacklevel=3)
    return old_value


def moved(where, names, new, stacklevel=4):
    """Warn (DeprecationWarning) that the keywords ``names`` of ``where`` moved into ``new`` (a hint such as
    "forcing=Forcing(gravity=...)"); nothing when ``names`` is empty."""
    if names:
        given = ", ".join(f"'{n}='" for n in names)
        warnings.warn(f"{where}: {given} {'is' if len(names) == 1 else 'are'} deprecated and will be removed in the "
                      f"next release; use {new}", DeprecationWarning, stacklevel=stacklevel)
