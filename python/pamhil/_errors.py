"""pamhil's exceptions."""


class Error(Exception):
    """A call of libpamhil-client failed; str(e) is the library's one-line
    reason (pamhil_client_error), e.g. "no pamhild for rig 3 on DDS domain 82
    within 5.0 s"."""


class LibraryNotFound(Error, OSError):
    """libpamhil-client could not be loaded; the message says where it was
    looked for ($PAMHIL_CLIENT_LIBRARY, else the installed soname)."""
