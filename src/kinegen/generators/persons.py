"""The person (a subject, or a pair of them) as every person-aware generator sees it: one definition
of each trial's person, of the three ways to sample and of their errors.

A `Condition.person` is None (the training people's population: a person drawn per sample in
proportion to their trials, so the person clusters of the real set are kept), a training person's
id, or "new" (a person effect drawn from the fitted distribution of persons).
"""

from __future__ import annotations

import numpy as np

from kinegen.data.profiles import ProfileSet
from kinegen.errors import located

NEW = "new"


def trial_persons(data: ProfileSet) -> np.ndarray:
    """Each trial's person as a string ("" where the set names none)."""
    if "subject" not in data.meta:
        return np.full(len(data), "", dtype=str)
    return np.asarray(data.meta["subject"]).astype(str)


def named_persons(persons: np.ndarray) -> list[str]:
    """The sorted person names, or [] where fewer than two are named."""
    names = sorted(set(np.asarray(persons).tolist()))
    return [] if len(names) < 2 or "" in names else names


def unknown_person(person: str, names: list[str]) -> Exception:
    return located(f"no training person {person!r} in this class (persons: {', '.join(names)}; or new, population)",
                   field="sample.person")


def no_persons(what: str) -> Exception:
    return located(f"this {what} model was fitted without two or more named people: it cannot sample a person",
                   field="sample.person")


def checked_person(person: str | None, names: list[str], what: str) -> str | None:
    """A Condition.person a model fitted on `names` can sample (None: the population, NEW, or one of
    them); a located error naming sample.person otherwise."""
    if person is None:
        return None
    if not names:
        raise no_persons(what)
    if person != NEW and person not in names:
        raise unknown_person(person, names)
    return person


def drawn_persons(n: int, person: str | None, names: list[str], counts: list[int], what: str,
                  rng: np.random.Generator) -> np.ndarray:
    """n person indices into `names` for a Condition.person: drawn in proportion to `counts` (None),
    all one person (an id), or -1 for a new person each ("new")."""
    person = checked_person(person, names, what)
    if person is None:
        if not names:
            return np.full(int(n), -1)
        weights = np.asarray(counts, float)
        return rng.choice(len(names), int(n), p=weights / weights.sum())
    return np.full(int(n), -1 if person == NEW else names.index(person))


MIN_SPLIT_PEOPLE = 4  # named people a class needs for an inner split by people (two a side)


def people_halves(persons: np.ndarray, rng: np.random.Generator) -> np.ndarray | None:
    """A mask of every trial of half of the named people (rounded up): the fitted part of an inner
    split whose other part is new people, as the battery's new-people way reads a generator; None
    where the class has fewer than MIN_SPLIT_PEOPLE named people."""
    names = sorted(set(persons.tolist()) - {""})
    if len(names) < MIN_SPLIT_PEOPLE:
        return None
    chosen = rng.permutation(names)[: (len(names) + 1) // 2]
    return np.isin(persons, chosen)


def person_halves(persons: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """A mask of half of every person's trials (rounded up): the fitted part of an inner split whose
    other part is new trials of the same people; a random half where that leaves either side empty."""
    fit = np.zeros(len(persons), bool)
    for p in sorted(set(persons.tolist())):
        own = rng.permutation(np.flatnonzero(persons == p))
        fit[own[: (len(own) + 1) // 2]] = True
    if fit.all() or (~fit).sum() < 2:
        fit[:] = False
        fit[rng.choice(len(persons), (len(persons) + 1) // 2, replace=False)] = True
    return fit
