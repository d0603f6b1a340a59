"""What the book's pages print besides figures: Markdown tables the MyST renderer typesets."""
import numpy as np


def table(head, rows):
    """A Markdown pipe table, for a page's ``Markdown(...)`` output.

    Parameters
    ----------
    head : list of str
        Column titles.
    rows : list of list
        The cells of each row, formatted with ``str``.

    Returns
    -------
    str
        The table's Markdown.
    """
    lines = ["| " + " | ".join(head) + " |", "|---" * len(head) + "|"]
    return "\n".join(lines + ["| " + " | ".join(str(c) for c in r) + " |" for r in rows])


def critical_branch_table(ds):
    """A Markdown table of the critical branches of a flutter dataset.

    For each configuration, how many ply angles have each branch critical (branch numbers as
    in ``flutter_mode``; 0 means no flutter below the search limit).

    Parameters
    ----------
    ds : xarray.Dataset
        A flutter dataset with ``flutter_mode`` over ``configuration`` and ``ply_angle``.

    Returns
    -------
    str
        A sentence naming the ply-angle range, then the table, in Markdown.
    """
    modes = ds.flutter_mode
    found = sorted({int(m) for m in np.unique(modes.values)})
    head = ["configuration"] + ["no flutter below the limit" if m == 0 else f"branch {m}" for m in found]
    rows = [[c] + [int((modes.sel(configuration=c) == m).sum()) or "—" for m in found]
            for c in modes.configuration.values]
    lo, hi = float(ds.ply_angle.min()), float(ds.ply_angle.max())
    return (f"Critical branch, counted over the {ds.sizes['ply_angle']} ply angles from {lo:g}° to {hi:g}°:\n\n"
            + table(head, rows))
