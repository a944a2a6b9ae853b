"""Study "Contact sensitivity" (issue 15): the running track's physical contact at contact stiffness
x0.3, x1, x3 and friction -/+50 %, results.json key ``running_contact_sensitivity``.

The running multibody track (:mod:`multibody.running`) engages through exudyn's C++ contact
(``engagement = "contact"``, the default, :mod:`multibody.contact`), whose stiffness, damping and
friction are assumptions (data/running.toml); ``engagement = "seats"`` (the former default: no-slip
seat springs switched per step) is the alternative engagement model.
This section measures how much they matter, for each variant of
:data:`comparisons.studies.running.CONTACT_VARIANTS` (stiffness factor scales rim and tooth contact
stiffness and damping together; friction factor scales ``friction_coefficient`` and
``roller_friction_coefficient``):

* **Fig 9 part**: steady flat-ground pitch-passing amplitudes of spans 1-5 at :data:`FIG9_SPEEDS_MPH`
  (:func:`comparisons.studies.running.contact_sensitivity_case`: one run per point, the production
  case duration, settling discarded), plus one ``engagement = "seats"`` run per speed at its own
  production step (the alternative engagement model), and each build's static idler offset and
  span tensions.  ``change_vs_nominal`` = largest span-amplitude change from the nominal contact
  variant over the nominal's largest span amplitude; judged against the flat-ground band
  (:data:`comparisons.studies.forced.FIG9_RELATIVE_BAND` of the largest span amplitude: the phase
  spread and step convergence of a single steady run).
* **Bump-ensemble part**: for each variant (and, with :data:`BUMP_SEATS_REFERENCE`, the seats) an
  ensemble of :data:`BUMP_MEMBERS` members over the first :data:`BUMP_COURSE_S` s of the bump course
  (:func:`comparisons.studies.running.bump_member`: steady lead-in ``settle_time_s`` discarded,
  :data:`comparisons.studies.running.PERTURBATION`), per span the median and 5-95 % band of every
  :data:`comparisons.studies.running.ENSEMBLE_KEYS`; each variant's median of ``peak_m`` and
  ``tension_p99_n`` is judged against the **nominal** variant's band
  (:func:`comparisons.studies.running.verdict`).  A failed member is listed with its cause; with
  fewer than :data:`comparisons.studies.running.MIN_USABLE` usable members the variant's statistics
  are missing with the reason.

The Fig 9 part's largest change per speed is the engagement-model spread by which the forced
section, which runs after this one, widens its Fig 9 verdicts against the running track
(:func:`comparisons.studies.forced.engagement_spread`).  All runs go through ``ctx.sweeper`` in
one batch (longest cases first).  Full report only (36
running-track simulations with the module constants, :func:`quick_text`); ``--quick`` returns a
section that says so and ``{"running_contact_sensitivity": {"skipped": "quick"}}``.
"""
from __future__ import annotations

import numpy as np

from continuum.shared.errors import TrackvibError

KEY = "running_contact_sensitivity"
TITLE = "Running track: sensitivity to the contact model (stiffness ×0.3 / ×1 / ×3, friction ±50 %)"

#: Fig 9 part: track speeds of the steady flat-ground runs, mph.
FIG9_SPEEDS_MPH = (4.2, 11.0)
#: Bump part: ensemble members per variant (tests shrink it).
BUMP_MEMBERS = 4
#: Bump part: reported course, s after the steady lead-in (the first obstacles; tests shrink it).
BUMP_COURSE_S = 10.0
#: Bump part: also a seats ensemble (the alternative engagement, no-slip ties) beside the contact variants.
BUMP_SEATS_REFERENCE = True
#: Bump part: the members' v and tension about the pre-bump running mean, the definition of the
#: forced section's bump ensemble (comparisons.studies.forced, ``about="running"``), so the
#: engagement range and the production ensemble measure the same quantity.
BUMP_ABOUT = "running"
#: Roadarm histories handed to the members every n-th sample (Hermite with exact rates, as the
#: forced section's ensemble: 250 Hz of the 1 kHz vehicle histories).
HISTORY_EVERY = 4
#: Ensemble outputs judged against the nominal's band: (label, ENSEMBLE_KEYS key, unit suffix).
JUDGED = (("peak", "peak_m", "m"), ("tension_p99", "tension_p99_n", "n"))
NOMINAL = "nominal"


def quick_text() -> str:
    """Why --quick skips this section, with the number of running-track simulations it needs
    (counted from the module constants, nothing run)."""
    n9, nb = len(fig9_cases()), len(variants() if BUMP_SEATS_REFERENCE else variants()[:-1]) * BUMP_MEMBERS
    return (f"This section runs only in the full report: it needs {n9 + nb} running-track simulations ({n9} steady "
            f"flat-ground runs: {len(variants())} engagement variants at {len(FIG9_SPEEDS_MPH)} speeds; {nb} bump-course "
            f"ensemble members of {BUMP_COURSE_S:g} s of course after the steady lead-in), minutes each, so --quick "
            "skips it.")


# ============================================================================= cases
def variants() -> list:
    """The variants of this section: ``(name, engagement, stiffness factor, friction factor)``, the
    contact variants of :data:`comparisons.studies.running.CONTACT_VARIANTS` then the seats
    reference (:data:`comparisons.studies.running.SEATS_REFERENCE`)."""
    from comparisons.studies import running as rs
    return [(n, "contact", float(ks), float(kf)) for n, ks, kf in rs.CONTACT_VARIANTS] + \
        [(rs.SEATS_REFERENCE[0], "seats", 1.0, 1.0)]


def _overrides(engagement, ks, kf) -> dict:
    from comparisons.studies import running as rs
    return rs.contact_overrides(ks, kf) if engagement == "contact" else {"engagement": "seats"}


def fig9_cases(speeds_mph=None) -> list:
    """Flat-ground cases (``kind = "fig9"``) per speed and variant, seats last per speed."""
    from comparisons.studies import running as rs
    cases, names = rs.contact_sensitivity_cases(FIG9_SPEEDS_MPH if speeds_mph is None else speeds_mph,
                                                rs.CONTACT_VARIANTS, seats_reference=True)
    return [dict(c, kind="fig9", variant=n) for c, n in zip(cases, names)]


def bump_histories(course_s=None):
    """Roadarm histories of the first ``course_s`` (default :data:`BUMP_COURSE_S`) s of the bump
    course, subsampled by :data:`HISTORY_EVERY` (cached vehicle run of the forced section)."""
    from comparisons.studies import forced
    hist = forced.truncated_histories(forced.bump_histories(None), BUMP_COURSE_S if course_s is None else course_s)
    return forced.SimpleHistories(hist, HISTORY_EVERY)


def bump_cases(hist, members=None, with_seats=None) -> list:
    """Ensemble member cases (``kind = "bump"``) of every variant over the whole of ``hist``."""
    from comparisons.studies import running as rs
    n = BUMP_MEMBERS if members is None else members
    seats = BUMP_SEATS_REFERENCE if with_seats is None else with_seats
    out = []
    for name, eng, ks, kf in variants():
        if eng == "seats" and not seats:
            continue
        cs = rs.bump_cases(hist, float(hist.time_s[-1]), n, overrides=_overrides(eng, ks, kf), about=BUMP_ABOUT)
        out += [dict(c, kind="bump", variant=name, engagement=eng, stiffness_factor=ks, friction_factor=kf)
                for c in cs]
    return out


def dispatch(case: dict) -> dict:
    """One sweeper entry point (module-level, picklable): ``kind`` ``"fig9"``
    (:func:`comparisons.studies.running.contact_sensitivity_case`) or ``"bump"``
    (:func:`comparisons.studies.running.bump_member`); the result carries ``kind`` and ``variant``."""
    from comparisons.studies import running as rs
    if case["kind"] == "fig9":
        fn = rs.contact_sensitivity_case
        inner = {k: v for k, v in case.items() if k not in ("kind", "variant")}
    elif case["kind"] == "bump":
        fn = rs.bump_member
        inner = case
    else:
        raise TrackvibError(f"contact sensitivity: case kind must be 'fig9' or 'bump', got {case['kind']!r}")
    return dict(fn(inner), kind=case["kind"], variant=case["variant"])


def run_all(fig9, bump, sweeper=None) -> list:
    """Every case in one batch, the long bump members first (the workers stay busy to the end);
    results in the order ``bump + fig9``."""
    from continuum.shared.sweep import run_cases
    return run_cases(dispatch, list(bump) + list(fig9), sweeper, desc="contact sensitivity")


# ============================================================================= Fig 9 part
def fig9_table(cases, results):
    """The Fig 9 table (:func:`comparisons.studies.running.contact_sensitivity_table`) with the
    verdict of each row's change against the flat-ground band of the nominal."""
    from comparisons.studies import forced
    from comparisons.studies import running as rs
    df = rs.contact_sensitivity_table([c["variant"] for c in cases], results)
    band = forced.FIG9_RELATIVE_BAND
    df["band_fraction_of_largest_span"] = band
    df["verdict"] = [("n/a" if not np.isfinite(c) else "inside band" if c <= band else "outside band")
                     for c in df["change_vs_nominal"]]
    df["runs"] = 1
    return df


def fig9_finding(df) -> dict:
    """Largest change of a contact variant and the seats' change, per speed and overall."""
    ok = df[np.isfinite(df["change_vs_nominal"])]
    var = ok[(ok["engagement"] == "contact") & (ok["variant"] != NOMINAL)]
    seats = ok[ok["engagement"] == "seats"]
    out = {"largest_variant": None, "seats": None, "failed": df[df["error"] != ""][["speed_mph", "variant", "error"]]
           .to_dict("records")}
    if len(var):
        r = var.loc[var["change_vs_nominal"].idxmax()]
        out["largest_variant"] = {"variant": r["variant"], "speed_mph": float(r["speed_mph"]),
                                  "change_vs_nominal": float(r["change_vs_nominal"]), "verdict": r["verdict"]}
    if len(seats):
        r = seats.loc[seats["change_vs_nominal"].idxmax()]
        out["seats"] = {"speed_mph": float(r["speed_mph"]), "change_vs_nominal": float(r["change_vs_nominal"]),
                        "by_speed": {f"{v:g}": float(c) for v, c in zip(seats["speed_mph"], seats["change_vs_nominal"])}}
    return out


def fig9_finding_text(f) -> str:
    """One line of :func:`fig9_finding`."""
    parts = []
    lv = f["largest_variant"]
    if lv is not None:
        parts.append(f"Fig 9: the largest change of a contact variant is {100 * lv['change_vs_nominal']:.1f} % of the "
                     f"nominal's largest span amplitude ({lv['variant']} at {lv['speed_mph']:g} mph, "
                     f"{lv['verdict'].replace(' band', '')} the ±{100 * _fig9_band():g} % flat-ground band)")
    else:
        parts.append("Fig 9: no contact variant has amplitudes beside a nominal")
    s = f["seats"]
    if s is not None:
        parts.append("the seat engagement differs from the contact nominal by "
                     + ", ".join(f"{100 * c:.1f} % at {v} mph" for v, c in s["by_speed"].items()))
    if f["failed"]:
        parts.append("failed: " + "; ".join(f"{r['variant']} at {r['speed_mph']:g} mph ({r['error']})"
                                           for r in f["failed"]))
    return "; ".join(parts) + "."


def _fig9_band() -> float:
    from comparisons.studies import forced
    return float(forced.FIG9_RELATIVE_BAND)


# ============================================================================= bump part
def bump_statistics(cases, results) -> dict:
    """Per variant (in :func:`variants` order): ``engagement``, factors, ``members``,
    ``usable_members``, ``failed`` [{member, cause}], ``member_wall_time_s`` (usable members), and either the ensemble statistics per span
    (``spans``: {"1": {key: band}}, ``conditions``) or ``missing`` (the reason: fewer than
    MIN_USABLE usable members)."""
    from comparisons.studies import running as rs
    out = {}
    for name, eng, ks, kf in variants():
        mine = [r for c, r in zip(cases, results) if c["variant"] == name]
        if not mine:
            continue
        failed = [{"member": int(r["member"]), "cause": r["error"]} for r in mine if "error" in r]
        v = {"engagement": eng, "stiffness_factor": ks, "friction_factor": kf, "members": len(mine),
             "usable_members": len(mine) - len(failed), "failed": failed,
             "member_wall_time_s": [float(r["wall_time_s"]) for r in mine if "wall_time_s" in r]}
        try:
            st = rs.ensemble_statistics(mine, len(mine))
        except TrackvibError as exc:
            v["missing"] = str(exc)
        else:
            v["spans"] = {str(s): st[str(s)] for s in rs.SPANS}
            v["conditions"] = st["conditions"]
        out[name] = v
    return out


def bump_rows(stats) -> list:
    """Per (variant, span): median and 5-95 % band of every ENSEMBLE_KEYS output, and the
    variant's medians of :data:`JUDGED` against the nominal's band (verdict, distance,
    ``*_change_vs_nominal_fraction`` = median / nominal median - 1); a missing variant gives one row
    per span with its reason."""
    from comparisons.studies import running as rs
    nominal = stats.get(NOMINAL, {}).get("spans")
    rows = []
    for name, v in stats.items():
        cond = v.get("conditions") or {}
        for s in rs.SPANS:
            row = {"variant": name, "span": s, "engagement": v["engagement"], "stiffness_factor": v["stiffness_factor"],
                   "friction_factor": v["friction_factor"], "members": v["members"],
                   "usable_members": v["usable_members"],
                   "failed": "; ".join(f"member {f['member']}: {f['cause']}" for f in v["failed"]),
                   "missing": v.get("missing", ""), "time_step_s": cond.get("time_step_s"),
                   "simulated_s": cond.get("simulated_s"), "lead_in_discarded_s": cond.get("lead_in_s"),
                   "window_reported_s": cond.get("window_s"), "band_percentiles": "5-95"}
            sp = (v.get("spans") or {}).get(str(s))
            for key in rs.ENSEMBLE_KEYS:
                base, unit = _split_unit(key)
                for q in ("median", "p05", "p95"):
                    row[f"{base}_{q}{unit}"] = float("nan") if sp is None else sp[key][q]
            for label, key, unit in JUDGED:
                row.update(_judged(label, unit, None if sp is None else sp[key],
                                   None if nominal is None else nominal[str(s)][key]))
            rows.append(row)
    return rows


def _split_unit(key) -> tuple:
    """'peak_m' -> ('peak', '_m'); 'energy_below_5hz_fraction' -> ('energy_below_5hz', '_fraction')."""
    base, _, unit = key.rpartition("_")
    return base, f"_{unit}"


def _judged(label, unit, band, nominal_band) -> dict:
    """The verdict columns of one judged output (NaN / 'n/a' without either band)."""
    from comparisons.studies import running as rs
    if band is None or nominal_band is None:
        return {f"{label}_verdict": "n/a", f"{label}_distance_{unit}": float("nan"),
                f"{label}_change_vs_nominal_fraction": float("nan")}
    vd = rs.verdict(band["median"], nominal_band)
    return {f"{label}_verdict": vd["verdict"], f"{label}_distance_{unit}": vd["distance"],
            f"{label}_change_vs_nominal_fraction": vd["error_vs_median"]}


def bump_finding(stats) -> dict:
    """Per judged output: the largest change of a contact variant's span median from the nominal's,
    relative to the nominal's largest span median, the seats' change, and the verdict counts."""
    from comparisons.studies import running as rs
    nominal = stats.get(NOMINAL, {}).get("spans")
    out = {"missing": {n: v["missing"] for n, v in stats.items() if "missing" in v}}
    if nominal is None:
        return out
    for label, key, _ in JUDGED:
        ref = np.array([nominal[str(s)][key]["median"] for s in rs.SPANS])
        scale = float(np.max(np.abs(ref)))
        per = {}
        for name, v in stats.items():
            if name == NOMINAL or "spans" not in v:
                continue
            med = np.array([v["spans"][str(s)][key]["median"] for s in rs.SPANS])
            k = int(np.argmax(np.abs(med - ref)))
            inside = sum(rs.verdict(float(m), nominal[str(s)][key])["verdict"] == "inside band"
                         for m, s in zip(med, rs.SPANS))
            per[name] = {"change_of_largest": float(abs(med[k] - ref[k]) / scale) if scale else float("nan"),
                         "span": int(rs.SPANS[k]), "spans_inside_band": int(inside), "engagement": v["engagement"]}
        contact = {n: p for n, p in per.items() if p["engagement"] == "contact"}
        top = max(contact, key=lambda n: contact[n]["change_of_largest"]) if contact else None
        seats = next((dict(p, variant=n) for n, p in per.items() if p["engagement"] == "seats"), None)
        out[label] = {"per_variant": per, "largest_variant": None if top is None else dict(contact[top], variant=top),
                      "seats": seats}
    return out


def bump_finding_text(f, cond_text) -> str:
    """One line of :func:`bump_finding`."""
    parts = []
    pk = f.get("peak")
    if pk is None:
        parts.append("Bump course: no nominal ensemble, so no variant is judged")
    else:
        lv, s = pk["largest_variant"], pk["seats"]
        if lv is not None:
            parts.append(f"Bump course ({cond_text}): the largest change of a contact variant's span-peak median is "
                         f"{100 * lv['change_of_largest']:.1f} % of the nominal's largest span peak ({lv['variant']}, "
                         f"span {lv['span']}; {lv['spans_inside_band']} of 5 spans inside the nominal's band)")
        if s is not None:
            parts.append(f"the seats' medians differ from the contact nominal's by up to "
                         f"{100 * s['change_of_largest']:.1f} % (span {s['span']}; {s['spans_inside_band']} of 5 spans "
                         "inside its band)")
        tp = f.get("tension_p99", {}).get("largest_variant")
        if tp is not None:
            parts.append(f"99th-percentile tension: up to {100 * tp['change_of_largest']:.1f} % ({tp['variant']}, "
                         f"span {tp['span']})")
    for name, why in f["missing"].items():
        parts.append(f"{name}: statistics missing ({why})")
    return "; ".join(parts) + "."


# ============================================================================= tables, figure, text
FIG9_SHOWN = ["speed_mph", "variant", "amplitude_span1_m", "amplitude_span2_m", "amplitude_span3_m",
              "amplitude_span4_m", "amplitude_span5_m", "change_vs_nominal", "verdict", "idler_offset_m",
              "mean_span_tension_n", "time_step_s", "error"]


def overview_table(df9, stats):
    """The compact inline table: one row per variant (static idler offset and mean static span
    tension at the first speed's build, the Fig 9 change per speed, the bump span-peak change and
    the spans inside the nominal's band, usable members)."""
    import pandas as pd
    from comparisons.studies import running as rs
    f = bump_finding(stats)
    rows = []
    for name, eng, ks, kf in variants():
        d = df9[df9["variant"] == name]
        row = {"variant": name, "engagement": eng}
        if len(d):
            first = d.iloc[0]
            row["idler_offset_m"] = first["idler_offset_m"]
            row["mean_static_tension_n"] = float(np.nanmean([first[f"static_tension_span{s}_n"] for s in rs.SPANS]))
            for _, r in d.iterrows():
                row[f"fig9_change_{r['speed_mph']:g}mph_fraction"] = r["change_vs_nominal"]
        v = stats.get(name)
        if v is not None:
            p = (f.get("peak") or {}).get("per_variant", {}).get(name)
            row["bump_peak_change_fraction"] = 0.0 if name == NOMINAL and "spans" in v else (
                p["change_of_largest"] if p else float("nan"))
            row["bump_peak_spans_inside"] = 5 if name == NOMINAL and "spans" in v else (
                p["spans_inside_band"] if p else float("nan"))
            row["usable_members"] = f"{v['usable_members']} of {v['members']}"
            row["missing"] = v.get("missing", "")
        rows.append(row)
    return pd.DataFrame(rows)


def _figure(df9, stats):
    from comparisons.output import pyplot
    from comparisons.studies import running as rs
    plt = pyplot()
    speeds = sorted(df9["speed_mph"].unique())
    fig, axes = plt.subplots(2, max(2, len(speeds)), figsize=(12, 8))
    names = [v[0] for v in variants()]
    width = 0.8 / len(names)
    x = np.arange(len(rs.SPANS))
    for j, v in enumerate(speeds):
        ax = axes[0, j]
        for i, n in enumerate(names):
            r = df9[(df9["speed_mph"] == v) & (df9["variant"] == n)]
            if len(r):
                a = [1000 * r.iloc[0][f"amplitude_span{s}_m"] for s in rs.SPANS]
                ax.bar(x + (i - len(names) / 2 + 0.5) * width, a, width, color=f"C{i}", label=n)
        ax.set_xticks(x, [f"span {s}" for s in rs.SPANS])
        ax.set_ylabel("pitch-passing amplitude (mm)")
        ax.set_title(f"flat ground, {v:g} mph (one steady run each)", fontsize=9)
        ax.grid(True, axis="y", alpha=0.3)
    axes[0, 0].legend(fontsize=7)
    for ax, (label, key, unit), scale, ylab in ((axes[1, 0], JUDGED[0], 100.0, "span peak |v| (cm)"),
                                                (axes[1, 1], JUDGED[1], 1e-3, "99th-percentile tension (kN)")):
        nom = (stats.get(NOMINAL) or {}).get("spans")
        if nom is not None:          # the nominal's band, grey, across each span's group
            for xi, s in zip(x, rs.SPANS):
                ax.fill_between([xi - 0.45, xi + 0.45], scale * nom[str(s)][key]["p05"], scale * nom[str(s)][key]["p95"],
                                color="0.85", zorder=0, label="nominal 5-95 % band" if s == rs.SPANS[0] else None)
        for i, n in enumerate(names):
            sp = (stats.get(n) or {}).get("spans")
            if sp is None:
                continue
            med = np.array([sp[str(s)][key]["median"] for s in rs.SPANS]) * scale
            lo = med - np.array([sp[str(s)][key]["p05"] for s in rs.SPANS]) * scale
            hi = np.array([sp[str(s)][key]["p95"] for s in rs.SPANS]) * scale - med
            ax.errorbar(x + (i - len(names) / 2 + 0.5) * width, med, yerr=[lo, hi], fmt="o", ms=4, capsize=3,
                        color=f"C{i}", label=n)
        ax.set_xticks(x, [f"span {s}" for s in rs.SPANS])
        ax.set_ylabel(ylab)
        ax.set_title("bump course: median and 5-95 % band of the members", fontsize=9)
        ax.legend(fontsize=6)
        ax.grid(True, axis="y", alpha=0.3)
    for ax in axes[1, 2:]:
        ax.axis("off")
    for ax in axes[0, len(speeds):]:
        ax.axis("off")
    fig.suptitle("Running track: contact stiffness ×0.3 / ×1 / ×3 and friction ±50 % against the nominal contact "
                 "and the seats")
    fig.tight_layout()
    return fig


def _fig9_conditions_text(df9) -> str:
    ok = df9[df9["error"] == ""]
    if not len(ok):
        return "no successful run"
    steps = ", ".join(f"{eng} {v:g} mph {h:g} s" for (eng, v), h in
                      ok.groupby(["engagement", "speed_mph"])["time_step_s"].first().items())
    return (f"one run per point (flat ground is not chaotic), dt = {steps}, {ok['simulated_s'].max():.2f} s simulated "
            f"({ok['settle_discarded_s'].max():g} s settling discarded, steady window {ok['window_s'].min():.2f}-"
            f"{ok['window_s'].max():.2f} s of whole pitch periods), band = ±{100 * _fig9_band():g} % of the nominal's "
            "largest span amplitude")


def _bump_conditions(stats) -> dict | None:
    return next((v["conditions"] for n, v in stats.items() if n == NOMINAL and "conditions" in v),
                next((v["conditions"] for v in stats.values() if "conditions" in v), None))


def _summary(f9, fb) -> str:
    parts = []
    lv, s = f9["largest_variant"], f9["seats"]
    if lv is not None:
        parts.append(f"On flat ground, changing the contact stiffness (×0.3 to ×3) or friction (±50 %) moves the "
                     f"steady pitch-passing amplitudes by at most {100 * lv['change_vs_nominal']:.1f} % of the nominal's "
                     f"largest span amplitude ({lv['variant']} at {lv['speed_mph']:g} mph).")
    if s is not None:
        parts.append(f"The engagement model itself matters {'more' if lv is not None and s['change_vs_nominal'] > lv['change_vs_nominal'] else 'less'}: "
                     f"the seat springs differ from the nominal contact by up to {100 * s['change_vs_nominal']:.1f} % "
                     f"({s['speed_mph']:g} mph).")
    pk = fb.get("peak")
    if pk is not None and pk["largest_variant"] is not None:
        lvb = pk["largest_variant"]
        others = [p for p in pk["per_variant"].values() if p["engagement"] == "contact"]   # nominal not in it
        inside = sum(p["spans_inside_band"] for p in others)
        n = 5 * len(others)
        parts.append(f"On the bump course the other contact variants' span-peak medians lie inside the nominal's 5-95 % "
                     f"ensemble band at {inside} of {n} (variant, span) points; the largest change is "
                     f"{100 * lvb['change_of_largest']:.1f} % of the nominal's largest span peak ({lvb['variant']}).")
    if fb["missing"]:
        parts.append("Missing: " + ", ".join(fb["missing"]) + " (too few usable members; reasons below).")
    return " ".join(parts) or "No variant produced numbers in this run (see the tables)."


def engagement_use_sentence(df9) -> str:
    """How the forced-response section uses this spread: its Fig 9 verdicts against the running
    track widened by the largest change per speed
    (:func:`comparisons.studies.forced.engagement_spread`, ``ENGAGEMENT_BAND_RULE``)."""
    from comparisons.studies import forced
    spread = forced.engagement_spread({"fig9": df9.to_dict("records")})
    if spread["not_measured"]:
        return f"The forced-response section cannot widen its Fig 9 verdicts by this spread: {spread['not_measured']}."
    return ("The forced-response section, which follows, judges its Fig 9 verdicts against the running track also "
            f"against this spread: the largest change per speed, {forced.engagement_spread_text(spread)} of the "
            "largest span amplitude, at the speed nearest each Fig 9 point.")


def _settings(df9, stats) -> list:
    from comparisons.studies import running as rs
    cond = _bump_conditions(stats)
    return [
        "variants: contact stiffness factor (rim and tooth stiffness and damping together) × "
        + ", ".join(f"{ks:g}" for ks in sorted({v[1] for v in rs.CONTACT_VARIANTS}))
        + "; friction factor (friction_coefficient, roller_friction_coefficient) × "
        + ", ".join(f"{kf:g}" for kf in sorted({v[2] for v in rs.CONTACT_VARIANTS}))
        + "; rims raised by multibody.running.rim_raise_m so the static geometry stays the nominal's",
        "alternative engagement: seats (no-slip seat ties, the former default) at its production step",
        f"Fig 9 part: {_fig9_conditions_text(df9)}",
        "bump part: first " + (f"{cond['window_s']:g}" if cond and cond.get("window_s") is not None else "?")
        + f" s of the bump course, vehicle roadarm histories, {rs.PERTURBATION}; "
        + (rs.conditions_text(cond) if cond else "no usable ensemble"),
    ]


def _quick_result():
    from comparisons.report import StudyResult
    text = quick_text()
    return StudyResult(KEY, TITLE, summary=text, findings=text,
                       results={KEY: {"skipped": "quick"}})


def run(ctx):
    """The section: quick -> skipped; full -> one batch of flat-ground and bump runs, tables, figure."""
    if ctx.quick:
        return _quick_result()
    f9_cases = fig9_cases()
    b_cases = bump_cases(bump_histories())
    out = run_all(f9_cases, b_cases, ctx.sweeper)
    b_res, f9_res = out[:len(b_cases)], out[len(b_cases):]
    df9 = fig9_table(f9_cases, f9_res)
    stats = bump_statistics(b_cases, b_res)
    return assemble(df9, stats)


def assemble(df9, stats):
    """The StudyResult from the Fig 9 table and the bump statistics (no simulation)."""
    import pandas as pd
    from comparisons.report import StudyResult
    from comparisons.studies import running as rs
    from continuum.shared.metrics import json_clean
    f9, fb = fig9_finding(df9), bump_finding(stats)
    cond = _bump_conditions(stats)
    cond_txt = rs.conditions_text(cond) if cond else "no usable ensemble"
    finding = {"fig9": fig9_finding_text(f9), "bump": bump_finding_text(fb, cond_txt)}
    dfb = pd.DataFrame(bump_rows(stats))
    overview = overview_table(df9, stats)
    results = {KEY: json_clean({
        "fig9": df9.to_dict("records"), "bump": stats, "fig9_finding": f9, "bump_finding": fb,
        "conditions": {"fig9": {"text": _fig9_conditions_text(df9), "runs_per_point": 1,
                                "band_fraction_of_largest_span": _fig9_band(),
                                "time_step_s": {f"{e} {v:g} mph": h for (e, v), h in
                                                df9.groupby(["engagement", "speed_mph"])["time_step_s"].first().items()},
                                "simulated_s": float(df9["simulated_s"].max()),
                                "settle_discarded_s": float(df9["settle_discarded_s"].max()),
                                "window_s": float(df9["window_s"].min())},
                       "bump": cond, "bump_text": cond_txt, "members_per_variant": BUMP_MEMBERS,
                       "course_s": BUMP_COURSE_S},
        "finding": finding})}
    captions = {"contact_sensitivity": (
        "Top: steady pitch-passing amplitude per span on flat ground, one bar per contact variant and the seats "
        "reference, at each speed. Bottom: bump-course span peak |v| and 99th-percentile station tension, median with "
        "the 5-95 % band of the ensemble members per variant, the nominal's band grey. Look at whether the variants' bars and medians stay "
        "within the nominal's (and how far the seats sit from it): that is how much the contact assumptions, and the "
        "engagement model itself, move the running-track reference.")}
    return StudyResult(KEY, TITLE, summary=_summary(f9, fb) + " " + engagement_use_sentence(df9),
                       findings=finding["fig9"] + " " + finding["bump"],
                       settings=_settings(df9, stats),
                       tables={"overview": overview, "fig9": df9, "bump": dfb},
                       shown={"fig9": FIG9_SHOWN}, linked=("bump",),
                       figures={"contact_sensitivity": _figure(df9, stats)}, captions=captions, results=results)
