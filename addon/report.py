"""Bake report lines from result.stats and the export's warnings.  bpy-free."""


def summary(stats, seconds, objects):
    conv = stats.get("shot_fraction")
    conv_text = f"{100.0 * conv:.1f}% of the emitted power shot" if conv is not None else "?"
    return (f"RadBake: {len(objects)} object(s), {stats.get('triangles', '?')} triangles, "
            f"{stats.get('elements', '?')} elements, {stats.get('iterations', '?')} "
            f"iterations, {conv_text}, stopped by {stats.get('stop_reason', '?')}, "
            f"{seconds:.1f} s")


def effects(stats):
    """One line: which effects were simulated and why (result.stats['effects'])."""
    eff = stats.get("effects") or {}
    if not eff:
        return "effects: (the solver reported none)"
    parts = []
    for name in sorted(eff):
        e = eff[name]
        on = e.get("on") if isinstance(e, dict) else bool(e)
        reason = e.get("reason", "") if isinstance(e, dict) else ""
        parts.append(f"{name} {'on' if on else 'off'}" + (f" ({reason})" if reason else ""))
    return "effects: " + "; ".join(parts)


def progress_line(p):
    it = p.get("iteration", 0)
    conv = p.get("convergence", 0.0) or 0.0
    return f"iteration {it}, {100.0 * conv:.1f}% shot, {p.get('elapsed_s', 0.0):.1f} s"
