"""The on-disk translation cache: hits are the same automaton and plan; damage is a miss."""

from __future__ import annotations

import json
import multiprocessing as mp
import os
from pathlib import Path

import pytest

from ltlreact.errors import TranslationLimit
from ltlreact.logic import spot_adapter as sa
from ltlreact.logic import translation_cache as tc
from ltlreact.planner import PlannerCache, plan
from ltlreact.ts import RobotTS

FORMULAS = ("GF a & GF b", "G(a -> X(!a U b)) & GF a", "FG(F a & F b & F c)",
            "F a & G(b -> F c)")


@pytest.fixture()
def cache_dir(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    monkeypatch.setenv("LTLREACT_CACHE_DIR", str(tmp_path))
    monkeypatch.delenv("LTLREACT_NO_CACHE", raising=False)
    monkeypatch.delenv("LTLREACT_CACHE_MAX_MB", raising=False)
    return tmp_path


def _no_spot(monkeypatch: pytest.MonkeyPatch) -> list[str]:
    """Make any real translation record its formula (a hit records nothing)."""
    calls: list[str] = []
    real = sa._limited

    def counting(make, norm, *args):  # type: ignore[no-untyped-def]
        calls.append(norm)
        return real(make, norm, *args)

    monkeypatch.setattr(sa, "_limited", counting)
    return calls


def _entries(root: Path) -> list[Path]:
    return sorted((root / "translations").glob("*.json"))


@pytest.mark.parametrize("text", FORMULAS)
def test_a_hit_is_the_same_automaton_without_spot(cache_dir: Path, text: str,
                                                  monkeypatch: pytest.MonkeyPatch) -> None:
    fresh = sa.translate(text)
    assert len(_entries(cache_dir)) == 1
    calls = _no_spot(monkeypatch)
    again = sa.translate(text)
    assert calls == [] and again == fresh and again.edges == fresh.edges
    assert again.degeneralization == fresh.degeneralization and again.aps == fresh.aps


def test_parity_automata_are_cached_too(cache_dir: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    fresh = sa.translate_parity("FG a | GF b")
    calls = _no_spot(monkeypatch)
    assert sa.translate_parity("FG a | GF b") == fresh and calls == []


def test_a_hit_gives_the_same_plan(cache_dir: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    line = {x: [(x + d, 1) for d in (-1, 1) if 0 <= x + d < 7] for x in range(7)}
    robots = [RobotTS.build(f"r{i}", line, start=3 * i, stay_cost=0,
                            labels={0: {"a"}, 6: {"b"}, 3: {"c"}}) for i in range(2)]
    formula = "G(a -> X(!a U b)) & GF a & GF c"
    monkeypatch.setenv("LTLREACT_NO_CACHE", "1")
    without = plan(robots, formula, cache=PlannerCache())
    assert _entries(cache_dir) == []   # off: nothing written
    monkeypatch.delenv("LTLREACT_NO_CACHE")
    first = plan(robots, formula, cache=PlannerCache())
    assert _entries(cache_dir)
    calls = _no_spot(monkeypatch)
    hit = plan(robots, formula, cache=PlannerCache())
    assert calls == []
    for p in (first, hit):
        assert (p.prefix, p.suffix, p.cost_prefix, p.cost_suffix, p.optimal) == (
            without.prefix, without.suffix, without.cost_prefix, without.cost_suffix,
            without.optimal)


@pytest.mark.parametrize("damage", ["garbage", "truncated", "empty", "wrong-key",
                                    "old-format", "bad-state"])
def test_a_damaged_entry_is_ignored_and_rewritten(cache_dir: Path, damage: str,
                                                  monkeypatch: pytest.MonkeyPatch) -> None:
    fresh = sa.translate("GF a & GF b")
    (path,) = _entries(cache_dir)
    good = path.read_text(encoding="utf-8")
    entry = json.loads(good)
    if damage == "garbage":
        path.write_bytes(b"\x00\xff not json")
    elif damage == "truncated":
        path.write_text(good[: len(good) // 2], encoding="utf-8")
    elif damage == "empty":
        path.write_text("", encoding="utf-8")
    elif damage == "wrong-key":
        entry["key"][-1] = "GF c"
        path.write_text(json.dumps(entry), encoding="utf-8")
    elif damage == "old-format":
        entry["format"] = tc.FORMAT + 1
        path.write_text(json.dumps(entry), encoding="utf-8")
    else:
        entry["value"]["edges"][0][0][0] = 99
        path.write_text(json.dumps(entry), encoding="utf-8")
    calls = _no_spot(monkeypatch)
    assert sa.translate("GF a & GF b") == fresh
    assert len(calls) == 1                       # a miss: Spot translated again
    assert json.loads(path.read_text(encoding="utf-8")) == json.loads(good)  # rewritten


def test_another_spot_version_is_a_miss(cache_dir: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    fresh = sa.translate("GF a & GF b")
    monkeypatch.setattr(sa, "spot_version", lambda: "0.0-other")
    calls = _no_spot(monkeypatch)
    assert sa.translate("GF a & GF b") == fresh and len(calls) == 1
    assert len(_entries(cache_dir)) == 2         # one entry per version


def test_other_options_or_text_are_misses(cache_dir: Path) -> None:
    where = tc.TranslationCache(cache_dir)
    b = sa.translate("GF a")
    where.store_buchi("2.13", "opts", "GF a", b)
    assert where.load_buchi("2.13", "opts", "GF a") == b
    assert where.load_buchi("2.13", "other opts", "GF a") is None
    assert where.load_buchi("2.13", "opts", "GFa") is None   # the exact text, not its parse


def test_a_hit_over_max_states_is_translated_again(cache_dir: Path) -> None:
    big = sa.translate("GF a & GF b & GF c")
    assert big.num_states > 1
    with pytest.raises(TranslationLimit):
        sa.translate("GF a & GF b & GF c", max_states=1)


def _on_disk(p: Path) -> int:
    st = p.stat()
    return max(st.st_size, st.st_blocks * 512)


def test_the_folder_stays_within_its_bound_least_recently_used_first(tmp_path: Path) -> None:
    bound = 10 * 4096   # entries are counted as whole blocks on disk
    where = tc.TranslationCache(tmp_path, max_bytes=bound)
    b = sa.translate("G(a -> X(!a U b)) & GF a")
    size = len(json.dumps(tc.buchi_to_json(b)))
    texts = [f"f{i}" for i in range(40)]
    for i, t in enumerate(texts):
        where.store_buchi("v", "o", t, b)
        os.utime(where._path(["buchi", "o", "v", t]), (1000 + i, 1000 + i))
        assert sum(_on_disk(p) for p in _entries(tmp_path)) <= bound
    kept = [t for t in texts if where.load_buchi("v", "o", t) is not None]
    assert 0 < len(kept) < len(texts) and size < 4096
    assert kept == texts[len(texts) - len(kept):]   # the newest survive


def test_small_answers_are_bounded_by_the_blocks_they_take(tmp_path: Path) -> None:
    # 200-byte facts: counted by bytes, a 64 MB bound would let 300,000 files hold 1.2 GB
    bound = 8 * 4096
    where = tc.TranslationCache(tmp_path, max_bytes=bound, name="facts")
    for i in range(30):
        where.store_fact("v", "atoms", f"F p{i}", [f"p{i}"])
        assert sum(_on_disk(p) for p in tmp_path.joinpath("facts").glob("*.json")) <= bound
    assert 0 < len(list(tmp_path.joinpath("facts").glob("*.json"))) <= 8


def test_an_entry_larger_than_the_bound_is_not_stored(tmp_path: Path) -> None:
    where = tc.TranslationCache(tmp_path, max_bytes=10)
    where.store_buchi("v", "o", "GF a", sa.translate("GF a"))
    assert _entries(tmp_path) == []


def test_an_unwritable_folder_is_a_no_op(tmp_path: Path) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("x", encoding="utf-8")
    where = tc.TranslationCache(blocker)           # translations/ cannot be made under a file
    where.store_buchi("v", "o", "GF a", sa.translate("GF a"))
    assert where.load_buchi("v", "o", "GF a") is None


def test_cache_root_and_bound_from_the_environment() -> None:
    assert tc.cache_root({"LTLREACT_NO_CACHE": "1", "LTLREACT_CACHE_DIR": "/c"}) is None
    assert tc.cache_root({"LTLREACT_NO_CACHE": "0", "LTLREACT_CACHE_DIR": "/c"}) == Path("/c")
    assert tc.cache_root({}) is None
    assert tc._max_bytes({"LTLREACT_CACHE_MAX_MB": "2"}) == 2 << 20
    assert tc._max_bytes({"LTLREACT_CACHE_MAX_MB": "many"}) == tc.MAX_BYTES


def _translate_all(root: str, out: mp.Queue) -> None:  # type: ignore[type-arg]
    os.environ["LTLREACT_CACHE_DIR"] = root
    out.put([tc.buchi_to_json(sa.translate(t)) for t in FORMULAS * 3])


def test_concurrent_processes_share_the_folder(tmp_path: Path) -> None:
    ctx = mp.get_context("fork")
    q = ctx.Queue()
    procs = [ctx.Process(target=_translate_all, args=(str(tmp_path), q)) for _ in range(4)]
    for p in procs:
        p.start()
    got = [q.get(timeout=120) for _ in procs]
    for p in procs:
        p.join(timeout=60)
        assert p.exitcode == 0
    assert all(g == got[0] for g in got)
    assert len(_entries(tmp_path)) == len(FORMULAS)
    where = tc.TranslationCache(tmp_path)
    for t in FORMULAS:
        assert where.load_buchi(sa.spot_version() or "", sa.TRANSLATE_OPTIONS, t) is not None
    assert not list((tmp_path / "translations").glob(".*.tmp"))   # no temporary left over


def test_equivalence_answers_are_kept_and_damage_is_a_miss(
        cache_dir: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    pairs = [("FG(a & GF b)", "X(FG(a & GF b))", True), ("a U b", "X(a U b)", False)]
    asked: list[tuple[str, str]] = []
    real = sa.spot.are_equivalent

    def counting(x, y):  # type: ignore[no-untyped-def]
        asked.append((str(x), str(y)))
        return real(x, y)

    monkeypatch.setattr(sa.spot, "are_equivalent", counting)
    for a, b, want in pairs:
        assert sa.are_equivalent(a, b) is want
    assert len(asked) == 2 and len(_entries(cache_dir)) == 2
    for a, b, want in pairs:                     # hits: Spot is not asked again
        assert sa.are_equivalent(a, b) is want
    assert len(asked) == 2
    for path in _entries(cache_dir):             # a stored answer that is not a bool
        entry = json.loads(path.read_text(encoding="utf-8"))
        entry["value"] = "yes"
        path.write_text(json.dumps(entry), encoding="utf-8")
    for a, b, want in pairs:
        assert sa.are_equivalent(a, b) is want
    assert len(asked) == 4                       # misses, asked and rewritten
    monkeypatch.setattr(sa, "spot_version", lambda: "0.0-other")
    assert sa.are_equivalent(*pairs[0][:2]) is True and len(asked) == 5


def test_a_hard_equivalence_is_bounded_and_prefix_independence_then_false(
        cache_dir: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import time

    from ltlreact.planner import cache as planner_cache

    # Spot decides FG X^20 c against its X in minutes and GBs (an untrusted spec's mutant did
    # that inside `ltlreact check`); the check runs in a child stopped at its bounds
    hard = "FG(F a & F b) & FG" + "X" * 20 + "c"
    t0 = time.monotonic()
    with pytest.raises(TranslationLimit, match="equivalence check"):
        sa.are_equivalent(hard, f"X({hard})", timeout=0.5)
    assert time.monotonic() - t0 < 10
    assert _entries(cache_dir) == []             # nothing is stored for an unfinished check
    monkeypatch.setattr(planner_cache, "PREFIX_CHECK_TIMEOUT_S", 0.5)
    t0 = time.monotonic()
    assert PlannerCache().prefix_independent(hard) is False   # the always-sound answer
    assert time.monotonic() - t0 < 10
    assert PlannerCache().prefix_independent("FG(F a & F b)") is True
