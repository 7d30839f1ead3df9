"""The battery's tables and sentences (kinegen.evaluation.battery computes; this only writes)."""

from __future__ import annotations

from kinegen.evaluation.battery import (CENTRED_FLOOR_LABEL, FLOOR_LABEL, FRESH_FLOOR_LABEL, MODE_LABEL, MODES, Rule,
                                        Verdict, below_floor, generator_floor)

Table = tuple[str, list[str], list[list[str]]]


def floor_label(result: dict, mode: str) -> str:
    """What a way's floor compares: two halves of the training trials, or a simulator's new trials."""
    fresh = result.get("fitted_floor") == "fresh" and mode != "new_people"
    if mode == "new_people" and result.get("new_people_floor") == "centred":
        return CENTRED_FLOOR_LABEL
    return FRESH_FLOOR_LABEL if fresh else FLOOR_LABEL[mode]


def range_label(result: dict, mode: str) -> str:
    """How the floor's range was read from its draws (`battery.Rule`)."""
    rule = Rule.stored(result)
    if rule.floor_range == "draws":
        return "central 95 %"
    return f"family-wise {100 * (1 - rule.alpha):.0f} % prediction range"


def _iv(d: dict) -> str:
    return f"{d['mean']:.2f} [{d['lo']:.2f}, {d['hi']:.2f}]"


def shown_cell(scores: dict, floor: dict, mode: str, tests) -> tuple[str, str]:
    """The (test, class) most clearly told apart (its interval's low end farthest above the floor's
    range); where none is, the one whose mean sits farthest above its floor's mean."""
    cells = [(t, c) for t in tests for c in scores]
    gap = lambda tc: scores[tc[1]][mode][tc[0]]["lo"] - floor[tc[1]][mode][tc[0]]["hi"]
    apart = [tc for tc in cells if gap(tc) > 0]
    if apart:
        return max(apart, key=lambda tc: (gap(tc), tc))
    return max(cells, key=lambda tc: (scores[tc[1]][mode][tc[0]]["mean"] - floor[tc[1]][mode][tc[0]]["mean"], tc))


def cell_text(scores: dict, floor: dict, mode: str, test: str, c: str, name_test: bool = False) -> str:
    s, f = scores[c][mode][test], floor[c][mode][test]
    mark = " ✗" if s["lo"] > f["hi"] else " ▽" if below_floor(test, mode, s, f) else ""
    return f"{test + ' ' if name_test else ''}{_iv(s)} vs floor {_iv(f)} ({c}){mark}"


def worst_cell(scores: dict, floor: dict, mode: str, test: str) -> str:
    """One test: the class most clearly told apart (or farthest above its floor's mean), both intervals."""
    _, c = shown_cell(scores, floor, mode, [test])
    return cell_text(scores, floor, mode, test, c)


STATE_HEAD = {"within": "within", "told apart": "✗ told apart", "near-copies": "▽ near-copies"}


def flagged(v: dict) -> bool:
    """A stored verdict flagged as near-copies somewhere, told apart elsewhere or not (`battery.Verdict.flagged`)."""
    return Verdict.of(v).flagged


def state(v: dict) -> str:
    """A stored verdict in a word: told apart, near-copies or within (`battery.Verdict.state`)."""
    return Verdict.of(v).state


def _listed(cells: list[str]) -> str:
    return ", ".join(cells[:4]) + (" …" if len(cells) > 4 else "")


def verdict_text(v: dict) -> str:
    if state(v) == "within":
        return "within the floor on every test and class"
    of = f" of {v['tested']}" if v.get("tested") else ""
    parts = [f"told apart by {len(v['told_apart'])}{of}: {_listed(v['told_apart'])}"] if v["told_apart"] else []
    if v.get("nearer"):
        parts.append(f"below the floor (near-copies) by {len(v['nearer'])}{of}: {_listed(v['nearer'])}")
    if v.get("copies"):
        parts.append(f"copying ratio below its floor on {_listed(v['copies'])}")
    return "; ".join(parts)


def ordered(names, order=()) -> list[str]:
    """Generators in `order` (evaluation.order, the report's rows), the others after, by name."""
    rank = {str(g): i for i, g in enumerate(order or ())}
    return sorted(names, key=lambda g: (rank.get(g, len(rank)), g))


def folds_note(result: dict, g: str) -> str:
    """"k of K people folds" where generator g was cross-fitted over fewer folds than the dataset has."""
    mine, every = result["generators"][g].get("folds"), len(result.get("people_folds", []))
    return f"{len(mine)} of {every} people folds" if mine and len(mine) < every else ""


def battery_tables(result: dict, order: list[str] | tuple = ()) -> list[Table]:
    """One table per way (new people, training people): generator × test, worst class."""
    tests = list(result["tests"])
    gens = ordered(result["generators"], order)
    out: list[Table] = []
    for mode in result.get("modes", MODES):
        rows = []
        for g in gens:
            r = result["generators"][g]
            floor = generator_floor(result, g)
            cells = [worst_cell(r["scores"], floor, mode, t) for t in tests]
            v = r["verdicts"][mode]
            star = " ★" if result["best"].get(mode) == g else ""
            if mode == "new_people" and folds_note(result, g):
                star += f" ({folds_note(result, g)})"
            extra = []
            if mode == "fitted":
                c = min(r["scores"], key=lambda k: r["scores"][k]["copying"]["mean"])
                extra = [f"{_iv(r['scores'][c]['copying'])} vs floor {_iv(floor[c]['copying'])} ({c})"
                         + (" ✗ copies" if c in r["copies"] else "")]
            rows.append([g + star, *cells, *extra, verdict_text(v)])
        header = ["generator", *[result["tests"][t] for t in tests],
                  *(["copying ratio (≈ 1: new trials; ≪ 1: copies)"] if mode == "fitted" else []), "verdict"]
        folds = len(result.get("people_folds", []))
        how = (f" ({folds} people folds, every person held out once)" if mode == "new_people" and folds > 1 else
               " (the held-out split only)" if mode == "new_people" else "")
        out.append((f"Battery {MODE_LABEL[mode]}{how}: mean [bootstrap 95 % interval] over {result['repeats']} draws"
                    f"{draws_note(result, mode, gens)}, "
                    f"worst class per test, beside the floor ({floor_label(result, mode)}: mean [{range_label(result, mode)} of "
                    f"{result['floor_draws']} draws]). ✗: interval wholly above the floor's range. "
                    + ("▽: a classifier's interval wholly below it (nearer the fitted trials than a real half is: "
                       "near-copies in its features). " if mode == "fitted" else "")
                    + "★ best, only where its interval separates from every other generator's", header, rows))
    return out


def draws_note(result: dict, mode: str, gens: list[str]) -> str:
    """How the repeats read the synthetic sets in `mode` (`evaluation.battery.synthetic_draws`),
    naming the generators whose set was too small for rows of their own (their interval is one
    set's: blind to their sampling spread)."""
    if result.get("synthetic_draws", "overlapping") != "disjoint":
        return " (subsamples of one synthetic set: the interval is blind to the generator's sampling spread)"
    short = [g for g in gens if mode in result["generators"][g].get("overlapping", [])]
    return (" (each its own synthetic rows" + (f"; {', '.join(short)}: subsamples of one set, too few rows for "
                                               "disjoint draws, the interval blind to its sampling spread" if short else "")
            + ")")


def power_line(power: dict) -> str:
    parts = []
    for label, d in power["differences"].items():
        seen = [t for t, v in d["tests"].items() if v["detected"]]
        parts.append(f"{label}: " + (f"detected by {', '.join(seen)}" if seen else "detected by no test"))
    mode = power.get("mode", "new_people")
    folds = power.get("folds")
    pooled = ("" if folds is None else f", pooled over {folds} people folds" if folds > 1
              else ", the held-out split only: stage=crossfit pools every person")
    head = (f"Power {MODE_LABEL[mode]} ({power['n']} per side{pooled}, class {power['class']}): " + "; ".join(parts) + ".")
    if not power["enough"]:
        head += (" Too small to judge this way (too few trials, or people who differ from each other more than "
                 "the known difference): a generator within the floor here may still differ.")
    return head


def battery_lines(result: dict) -> list[str]:
    """Verdict sentences first, then power, then copying."""
    lines = [power_line(p) for p in result["power"].values()]
    for mode in result.get("modes", MODES):
        best = result["best"].get(mode)
        within = [g for g, r in result["generators"].items() if r["verdicts"][mode]["within"]]
        text = (f"{MODE_LABEL[mode].capitalize()}: "
                + (f"within the floor on every test: {', '.join(within)}" if within else "no generator is within the floor")
                + "; " + (f"best {best} (separated from the others)" if best else "no generator is separated from the "
                          "others (intervals overlap), so none is starred") + ".")
        lines.append(text)
    copiers = {g: r["copies"] for g, r in result["generators"].items() if r["copies"]}
    if copiers:
        lines.append("Copying (closer to the training trials than new trials of the same people are): "
                     + "; ".join(f"{g} on {', '.join(c)}" for g, c in copiers.items()) + ".")
    near = {g: r["nearer"] for g, r in result["generators"].items() if r.get("nearer")}
    if near:
        lines.append("Nearer the training trials than a real half of them is, by a classifier (interval wholly below "
                     "the floor's range, trial-level folds: near-copies in that test's features, which the copying "
                     "ratio between whole profiles can miss): "
                     + "; ".join(f"{g} on {', '.join(c)}" for g, c in near.items()) + ".")
    return lines
