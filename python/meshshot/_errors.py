"""The exceptions and warnings meshshot raises: a library error in, its one-line message out."""


class MeshshotError(ValueError):
    """An error meshshot reports: a bad option, a mesh that cannot be drawn, a file that cannot
    be read. ``str(e)`` is the one line the command line prints after ``meshshot: error:``."""


class MeshshotOSError(MeshshotError, OSError):
    """A file that could not be read or written because of the operating system (missing,
    not permitted, ...): also an ``OSError``, with ``errno`` set when the system gave one."""


class MeshshotWarning(UserWarning):
    """What the command line prints as ``warning:`` (e.g. scalars clamped to the colour map)."""


for _cls in (MeshshotError, MeshshotOSError, MeshshotWarning):
    _cls.__module__ = "meshshot"
