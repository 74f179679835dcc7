"""Writing several files all or nothing: under temporary names first, renamed at the end."""

from contextlib import contextmanager
import os
from pathlib import Path


def temporary_name(path, suffix=''):
    """Return a hidden name beside ``path`` for writing it before the rename."""
    path = Path(path)
    return path.with_name(f'.{path.stem}.{os.getpid()}.partial{suffix or path.suffix}')


@contextmanager
def all_or_nothing(error_class):
    """
    Yield a mapping {temporary path: final path} that the caller fills as it writes.

    When the block ends, every temporary file is renamed to its final path; a file already at a
    final path is moved aside first and removed only once every rename has succeeded.  When
    anything fails, the files moved aside come back, every temporary file is removed, and an
    OSError becomes ``error_class``: the user's files are as they were, with no partial file.
    """
    staged, moved_aside, renamed = {}, {}, []
    try:
        yield staged
        for final in staged.values():
            if Path(final).is_dir():
                raise error_class(f'{final}: is a folder; nothing was written')
        for temporary, final in staged.items():
            final = Path(final)
            if final.exists():
                moved_aside[final] = temporary_name(final, '.old')
                os.replace(final, moved_aside[final])
            os.replace(temporary, final)
            renamed.append(final)
    except OSError as error:
        for final in renamed:
            final.unlink()
        for final, old in moved_aside.items():
            os.replace(old, final)
        moved_aside.clear()
        raise error_class(f'{error.filename}: cannot write ({error.strerror})') from None
    finally:
        for path in [*staged, *moved_aside.values()]:
            if Path(path).exists():
                Path(path).unlink()
