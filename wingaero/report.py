"""What the book's pages print besides figures: Markdown tables and phrases the MyST renderer typesets."""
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


def quotient_error(quotient, *errors):
    """The estimated error of a quotient of two results, from their estimated relative errors.

    To first order the relative errors of a quotient's terms add; their sum assumes nothing of how
    they are related (they may share a sign or cancel).

    Parameters
    ----------
    quotient : float, numpy.ndarray or xarray.DataArray
        The quotient [-].
    *errors : float, numpy.ndarray or xarray.DataArray
        The estimated relative errors of its numerator and denominator [-].

    Returns
    -------
    float, numpy.ndarray or xarray.DataArray
        The quotient's estimated absolute error [-].
    """
    return quotient * sum(errors)


def pick_with_error(values, errors, pick):
    """The smallest, median or largest of some results, with its estimated error.

    NaN results (none below the search limit) are left out. The smallest, the median and the largest rise with
    every one of the results, so with each result anywhere within its error the pick lies between ``pick`` of the
    results less their errors and ``pick`` of the results plus them (another point within its error can become the
    smallest or the median); the error given is the larger distance of those bounds from the pick.

    Parameters
    ----------
    values : array_like
        The results, of any shape.
    errors : array_like
        Their estimated errors, of the same shape.
    pick : {numpy.min, numpy.median, numpy.max}
        Which result.

    Returns
    -------
    (float, float)
        The result picked and its estimated error.
    """
    values, errors = np.ravel(values), np.ravel(errors)
    finite = np.isfinite(values)
    values, errors = values[finite], errors[finite]
    value = pick(values)
    return float(value), float(max(value - pick(values - errors), pick(values + errors) - value))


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
    return (f"Critical branch, counted over the {ds.sizes['ply_angle']} ply angles from {degrees(lo)} to "
            f"{degrees(hi)}:\n\n"
            + table(head, rows))


def degrees(angle):
    """An angle for the prose, with a minus sign rather than a hyphen.

    Parameters
    ----------
    angle : float
        The angle [deg].

    Returns
    -------
    str
        ``-57.0`` as ``"−57°"``.
    """
    return f"{angle:g}°".replace("-", "−")


def ranges(runs):
    """Runs of ply angles [deg] for the prose: [(-57, -49), (6, 6)] -> "−57 to −49°, 6°"; "none" when empty.

    Parameters
    ----------
    runs : list of (float, float)
        (first, last) of each run, as :func:`wingaero.claims.bands` returns them.

    Returns
    -------
    str
        The runs, comma-separated.
    """
    return ", ".join(degrees(a) if a == b else f"{a:g} to {degrees(b)}".replace("-", "−") for a, b in runs) or "none"


def higher_branch_runs(ds, by="configuration"):
    """The runs of ply angles where a branch above 3 is critical, each against its neighbours, in words.

    Parameters
    ----------
    ds : xarray.Dataset
        A flutter dataset with ``flutter_mode``, ``flutter_speed_parameter`` and ``flutter_frequency_parameter``
        over ``ply_angle`` and ``by``.
    by : str
        The other dimension (one curve per value).

    Returns
    -------
    list of str
        One phrase per run: the curve, the branch, its ply angles, λ_F and Ω_F there and at the ply angles on
        either side.
    """
    phrases = []
    for value in ds[by].values:
        line = ds.sel({by: value})
        branch, phi = line.flutter_mode.values, line.ply_angle.values
        high = branch > 3
        for start in np.flatnonzero(high & (branch != np.r_[0, branch[:-1]])):
            end = start + 1
            while end < phi.size and branch[end] == branch[start]:
                end += 1
            run, sides = slice(start, end), [k for k in (start - 1, end) if 0 <= k < phi.size and branch[k] > 0]

            def span(name, where):
                x = line[name].values[where]
                return f"{np.min(x):.3g}" + (f" to {np.max(x):.3g}" if np.ptp(x) else "")
            phrases.append(f"{value}: branch {branch[start]} at {ranges([(phi[start], phi[end - 1])])}, "
                           f"$\\lambda_F$ = {span('flutter_speed_parameter', run)} and $\\Omega_F$ = "
                           f"{span('flutter_frequency_parameter', run)}"
                           + (f", against $\\lambda_F$ = {span('flutter_speed_parameter', sides)} and $\\Omega_F$ = "
                              f"{span('flutter_frequency_parameter', sides)} of branch "
                              + " and ".join(sorted({str(branch[k]) for k in sides})) + " on either side" if sides else
                              ", between ply angles without flutter below the limit"))
    return phrases


#: the book's page of each of the paper's figures (and of its conclusions)
FIGURE_PAGES = {"2": "05-fig02-divergence", "3": "06-fig03-warping", "4": "07-fig04-05-store-frequencies",
                "5": "07-fig04-05-store-frequencies", "6": "08-fig06-07-clean-flutter", "7": "08-fig06-07-clean-flutter",
                "8": "09-fig08-09-store-flutter", "9": "09-fig08-09-store-flutter", "10": "10-fig10-hump",
                "11": "11-fig11-12-swept-store-flutter", "12": "11-fig11-12-swept-store-flutter",
                "Conclusions": "12-claims"}
#: what each verdict means, for the book's legends
VERDICT_MEANING = {
    "reproduced": "the criterion holds, and the claim is independent of the wing's calibration",
    "fitted": "the criterion holds, but the unstated wing was chosen to make it hold: no evidence",
    "partly": "the effect shows, with another range or magnitude",
    "not": "the criterion fails",
    "by construction": "the model's structure makes it hold for any wing: a check of the code, not a finding",
}


#: the order the findings are listed in, what did not reproduce first
LEAD = ("not", "partly", "fitted", "reproduced", "by construction")


def paper_figures(figure):
    """A claim's figures in words.

    Parameters
    ----------
    figure : str
        A claim's ``figure`` (``"8, 9"``, ``"6, Conclusions"``).

    Returns
    -------
    str
        "the paper's Figs. 8 and 9", "the paper's Fig. 6, conclusions".
    """
    parts = [p.strip() for p in figure.split(",")]
    figs = [p for p in parts if p[0].isdigit()]
    named = ([("Figs. " if len(figs) > 1 else "Fig. ") + " and ".join(figs)] if figs else []) + [
        p.lower() for p in parts if not p[0].isdigit()]
    return "the paper's " + ", ".join(named)


def figure_box(rows, figures, sense, symbols=str):
    """The box a figure page opens with: what the paper says, what the data show, the verdicts.

    Parameters
    ----------
    rows : list of dict
        Claims rows (:func:`wingaero.claims.evaluate`).
    figures : tuple of str
        The paper figures the page recomputes (``("8", "9")``).
    sense : str
        The ply-angle sense of the paper case (``"clockwise"``: the mirror of the paper's definition).
    symbols : callable
        Text to the reader's symbols (:func:`wingaero.claims.as_symbols`).

    Returns
    -------
    str
        A MyST ``admonition`` in Markdown.
    """
    mine = [r for r in rows if set(figures) & {p.strip() for p in r["figure"].split(",")}]
    named = paper_figures(", ".join(figures))
    lines = [f":::{{admonition}} {named[0].upper()}{named[1:]}: what the paper says, what this page finds",
             ":class: note", ""]
    for r in mine:
        lines.append(f"- The paper: “{symbols(r['claim'])}.” This page: {symbols(r['number'])}. "
                     f"Verdict: **{r['verdict']}** ({VERDICT_MEANING[r['verdict']]}).")
    if not mine:
        lines.append("- The paper states no claim about this figure beyond what it plots.")
    mirrored = sense == "clockwise"
    lines += ["", f"The paper's ply angle φ is used in the {sense} sense"
              + (", the mirror image of the paper's stated definition: the sense is one of the unknowns the calibration "
                 "of the unstated wing chose ({doc}`17-calibration`), because with the paper's own sense the model does "
                 "not show what the paper says of its flutter figures ({doc}`13-assumptions`)" if mirrored
                 else ", as the paper defines it")
              + ". The paper's figures are not legible in the text available: every comparison here is with the "
              "paper's words, not with its curves. Criteria and verdicts: {doc}`12-claims`; all findings: "
              "{doc}`12b-findings`.", ":::"]
    return "\n".join(lines)


def findings_table(rows, symbols=str):
    """A Markdown table of the claims, one row each: figure, claim, verdict, deciding number, page.

    Parameters
    ----------
    rows : list of dict
        Claims rows (:func:`wingaero.claims.evaluate`).
    symbols : callable
        Text to the reader's symbols (:func:`wingaero.claims.as_symbols`).

    Returns
    -------
    str
        The table's Markdown.
    """
    def page(r):
        first = r["figure"].split(",")[0].strip()
        return f"{{doc}}`{FIGURE_PAGES[first]}`"
    ranked = sorted(rows, key=lambda r: LEAD.index(r["verdict"]))  # stable: the paper's order within a verdict
    return table(["paper figure", "claim", "verdict", "deciding number", "page"],
                 [(paper_figures(r["figure"])[len("the paper's "):], symbols(r["claim"]),
                   f"**{r['verdict']}**" + (" (a calibration target)" if r["calibration_targets"] and r["verdict"] != "fitted"
                                            else ""),
                   symbols(r["number"]), page(r)) for r in ranked])
