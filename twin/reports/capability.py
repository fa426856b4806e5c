"""`twin capability`'s words: the answer first (can the cell prove each decision, and how far it
is from capable), then per decision its type-1 figures, reproducibility, TUR and risks."""

from __future__ import annotations

import math


def _um(v: float) -> str:
    return f"{v * 1e3:.1f} µm"


def _n(v: float, fmt: str = ".2f") -> str:
    return "∞" if v is None or (isinstance(v, float) and math.isinf(v)) else format(v, fmt)


def _pct(v) -> str:
    return "–" if v is None else f"{v * 100:.1f} %"


def headline(d: dict) -> str:
    if "reason" in d:
        return f"{d['name']}: not rated ({d['reason']})"
    t1, c = d["type1"], d["counted"]
    iso = next(v for k, v in d["risks"].items() if k.startswith("ISO"))
    return (f"{d['name']}: {'capable' if d['capable'] else 'not capable'}: TUR {_n(d['tur_stated'])} stated "
            f"({_n(d['tur_actual'])} as measured; 4 asked); type-1 Cg {_n(t1['cg'])}, Cgk {_n(t1['cgk'])} (Bosch asks "
            f"1.33); the cell's ISO 14253-1 rule: false accept {_pct(iso.get('false_accept'))} (of those accepted "
            f"{_pct(iso.get('out_of_accepted'))}), false reject {_pct(iso.get('false_reject'))} of all parts, "
            f"modelled; counted {c['false_accept']} and {c['false_reject']} of {c['n']} cells")


def text(result: dict) -> str:
    lines = [f"capability of {result['scenario']} (seed {result['seed']}): type-1 on cell {result['world_seed']}, "
             f"{result['docked']['type1']} of {result['runs']} runs docked; reproducibility "
             f"{result['docked']['reproducibility']} of {result['trials']} cells docked"]
    lines += ["  " + headline(d) for d in result["decisions"]]
    return "\n".join(lines)


def markdown(result: dict) -> str:
    out = [f"# Measurement capability: {result['scenario']}", "",
           f"Seed {result['seed']}. Type-1 study: {result['runs']} dockings of one as-built cell (seed "
           f"{result['world_seed']}), only the instruments' random errors drawn anew ({', '.join(result['redrawn'])}); "
           f"{result['docked']['type1']} docked. Reproducibility: {result['trials']} cells drawn anew (the trial seeds "
           f"of `twin montecarlo --seed {result['seed']}`); {result['docked']['reproducibility']} docked. A measurement's "
           "error is measured − true, the twin's truth standing in for a calibrated master.", "",
           "## The answer", ""] + [f"- {headline(d)}" for d in result["decisions"]]
    out += ["", "Capable: a TUR of at least 4 on the U the cell states (ANSI/NCSL Z540.3's older rule; TUR = L / U, "
            "the distance from the nominal 0 to the limit over the expanded uncertainty, 95 %). Bosch booklet 10's "
            "Cg and Cgk ≥ 1.33 ask more: a repeatability of at most 1/40 of the tolerance. The risks are global "
            "(shares of all parts) unless said: \"of those accepted\" is the share of accepted parts that are out.", "",
            "## Type-1 study and reproducibility", "",
            "| decision | limit L | U stated | bias | repeatability s [95 %] | Cg | Cgk | σ_GRR | σ parts | %GRR | ndc | U as measured | TUR stated | TUR measured |",
            "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for d in result["decisions"]:
        if "reason" in d:
            out.append(f"| {d['name']} | {d['reason']} |" + " |" * 12)
            continue
        t1, r = d["type1"], d["reproducibility"]
        out.append(f"| {d['name']} | {_um(d['limit'])} | {_um(d['u95_stated'])} | {_um(t1['bias'])}"
                   f"{' (significant)' if t1['bias_significant'] else ''} | {_um(t1['repeatability'])} "
                   f"[{t1['repeatability_ci'][0] * 1e3:.1f}, {t1['repeatability_ci'][1] * 1e3:.1f}] | {_n(t1['cg'])} | "
                   f"{_n(t1['cgk'])} | {_um(r['sigma_grr'])} | {_um(r['sigma_parts'])} | {_n(r['grr_percent'], '.0f')} % | "
                   f"{_n(r['ndc'], 'd')} | {_um(r['actual_u95'])} | "
                   f"{_n(d['tur_stated'])} | {_n(d['tur_actual'])} |")
    out += ["", "## Decision risks", "",
            "Global risks over the process the reproducibility study drew (its true values), the measurement as "
            "its error measured there (bias, σ_GRR, normal: assumed), each guard band's acceptance limit A "
            "(accept when measured ≤ A). JCGM 106:2012 §9; RSS, Dobbert and RP-10 factors from Sandia's suncal. "
            f"The last row is the guard band that meets a false accept of {result['max_false_accept'] * 100:g} % "
            "(ANSI/NCSL Z540.3 asks 2 %).", ""]
    for d in result["decisions"]:
        if "reason" in d:
            continue
        c, s = d["counted"], d["specific"]
        out += [f"### {d['name']}: {d['text']}", "",
                "| guard band | A | accepted | false accept | out of those accepted | false reject |",
                "|---|---|---|---|---|---|"]
        for name, r in d["risks"].items():
            if r["acceptance_limit"] is None:
                out.append(f"| {name} | none (TUR ≤ 1) | | | | |")
            elif r.get("no_reading_passes"):
                out.append(f"| {name} | {_um(r['acceptance_limit'])}: no reading passes | 0 | 0 | – | "
                           f"{_pct(r['false_reject'])} (every part in) |")
            else:
                out.append(f"| {name} | {_um(r['acceptance_limit'])} | {_pct(r['accepted'])} | "
                           f"{_pct(r['false_accept'])} | {_pct(r['out_of_accepted'])} | {_pct(r['false_reject'])} |")
        out += ["", f"The cell's own decisions over the {c['n']} docked cells: {c['accepted']} accepted, "
                f"{c['truly_in']} truly in; false accept {c['false_accept']} ({_pct(c['false_accept_share'])}, 95 % "
                f"[{_pct(c['false_accept_ci'][0])}, {_pct(c['false_accept_ci'][1])}]), false reject {c['false_reject']} "
                f"({_pct(c['false_reject_share'])}, [{_pct(c['false_reject_ci'][0])}, {_pct(c['false_reject_ci'][1])}]).",
                "", f"Specific risk at the type-1 cell's median measured value, {_um(s['measured'])} (its true value "
                f"{_um(s['true_median'])}): P(out) {_pct(s['stated'])} as the cell states its measurement, "
                f"{_pct(s['actual'])} with its measured bias and repeatability.", ""]
    out += ["![operating characteristics](oc.png)", "",
            "Each decision's probability of acceptance against the true value under each guard band; the dots are "
            "the cell's own decisions (0 rejected, 1 accepted) over the reproducibility study's cells.", ""]
    return "\n".join(out)


def choice_text(result: dict) -> str:
    """`--choose`: each entry cheapest first, its worst joint's TUR, and the choice."""
    lines = [f"which {result['kind']} makes the joints' decisions capable ({result['scenario']}, seed {result['seed']}; "
             "TUR ≥ 4 on the stated U, each entry proven by its own type-1 and reproducibility study on common seeds):"]
    for e in result["entries"]:
        per = ", ".join(f"{k} {_n(j['tur_stated'])} ({_n(j['tur_actual'])} measured)" for k, j in e["joints"].items())
        lines.append(f"  {e['name']} (price class {e['price_class']}): {'capable' if e['capable'] else 'not capable'}; "
                     f"TUR {per}")
    if result["capable"]:
        lines.append(f"the cheapest capable: {result['chosen']}")
    else:
        lines.append(f"none in the catalogue is; the closest, {result['closest']}, misses a TUR of 4 by "
                     f"{result['tur_short_by']:.2f}")
    return "\n".join(lines)
