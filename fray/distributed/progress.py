"""Waiting for a batch of tasks: a progress bar over `as_completed`, every wait bounded.

Results are handed over as they finish, so whatever finished before an error or a
Ctrl-C is kept by the caller (frames are on disk already, tiles in the mosaic); the
futures still pending are cancelled so the cluster stops working for nobody.
"""

from __future__ import annotations

import sys

__all__ = ["WorkTimeout", "run_all"]


class WorkTimeout(TimeoutError):
    """The tasks were not all done within the time allowed."""


def run_all(client, futures, on_done, timeout, desc="", unit="task", quiet=False):
    """Call ``on_done(result)`` for each future of `futures` as it finishes, within
    `timeout` seconds for all; the first task error is raised (the rest cancelled), as
    is KeyboardInterrupt after cancelling what is pending."""
    from distributed import TimeoutError as DaskTimeout
    from distributed import as_completed

    bar = None
    if not quiet:
        from tqdm import tqdm

        bar = tqdm(total=len(futures), unit=unit, desc=desc, file=sys.stderr, delay=1.0,
                   leave=False)
    pending = set(futures)
    try:
        for future in as_completed(futures, timeout=timeout):
            pending.discard(future)
            on_done(future.result(timeout=timeout))  # the task's own error, if it failed
            if bar is not None:
                bar.update()
    except (DaskTimeout, TimeoutError) as e:
        cancel(client, pending)
        raise WorkTimeout(f"{len(pending)} of {len(futures)} {unit}s not done after "
                          f"{timeout:g} s") from e
    except BaseException:
        cancel(client, pending)
        raise
    finally:
        if bar is not None:
            bar.close()


def cancel(client, futures):
    """Cancel `futures` without waiting long for a scheduler that may be gone."""
    if futures:
        try:
            client.cancel(list(futures), asynchronous=False)
        except Exception:  # the scheduler is unreachable: it will drop them with us
            pass
