"""Bake report lines from result.stats and the export's warnings.  bpy-free."""


def summary(stats, seconds, objects):
    conv = stats.get("shot_fraction")
    conv_text = f"{100.0 * conv:.1f}% of the emitted power shot" if conv is not None else "?"
    return (f"RadBake: {len(objects)} object(s), {stats.get('triangles', '?')} triangles, "
            f"{stats.get('elements', '?')} elements, {stats.get('iterations', '?')} "
            f"iterations, {conv_text}, stopped by {stats.get('stop_reason', '?')}, "
            f"{seconds:.1f} s{_subdivision_text(stats)}{_memory_text(stats)}{_error_text(stats)}")


def _memory_text(stats):
    """The solver's memory estimate (checked before the bake allocated anything)."""
    peak = stats.get("memory_estimate_bytes")
    if not peak:
        return ""
    text = f"{peak / 1e9:.1f} GB" if peak >= 1e9 else f"{peak / 1e6:.0f} MB"
    return f", memory about {text}"


def _subdivision_text(stats):
    """Paper Table 1: the share of the solve spent on adaptive subdivision."""
    sec = stats.get("seconds") or {}
    sub, solve = sec.get("subdivision", 0.0), sec.get("solve", 0.0)
    if not stats.get("refined_triangles") or not solve:
        return ""
    return (f", {stats['refined_triangles']} triangles refined at shadow boundaries "
            f"({100.0 * sub / solve:.0f}% of the solve)")


def _error_text(stats):
    """The solver's estimate of what is still missing, and what to do about it."""
    err = stats.get("estimated_error")
    if err is None:
        return ""
    worst = stats.get("region_error") or 0.0
    hint = " (raise the target convergence to reduce it)" if max(err, worst) > 0.01 else ""
    # Where a region holds little of the power (a sun-lit interior) the mean hides it: the
    # worst regions' own estimate (core/region_error.h), said where it is the larger.
    where = (f", {100.0 * worst:.0f}% in the worst-lit regions" if worst > max(2.0 * err, 0.005) else "")
    return f", estimated remaining error {100.0 * err:.1f}% of the lit surfaces' mean radiosity{where}{hint}"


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


def shown_convergence(p):
    """The share shot as a progress bar shows it: the solver's estimate that moves with every
    shot (within a batch of shots one reduction ranked, the exact figure holds still)."""
    return p.get("convergence_shown", p.get("convergence", 0.0)) or 0.0


def progress_line(p):
    """One status line. Between iterations: iterations done, share of the power shot, solve
    time. A large scene's iteration shoots many visibility maps and can take seconds, so
    while one runs the line also says how far into it the solver is (maps shot of all)."""
    it = p.get("iteration", 0)
    conv = shown_convergence(p)
    # Past 99% a tenth of a per cent is most of what is left (the region check goes on to 99.97%).
    line = f"iteration {it}, {100.0 * conv:.{2 if conv >= 0.99 else 1}f}% shot, {p.get('elapsed_s', 0.0):.1f} s"
    shot, shots = p.get("shot", 0), p.get("shots", 0)
    if p.get("running") and shots > 1 and shot < shots:
        line += f" (iteration {it + 1}: map {shot + 1} of {shots})"
    # Past the target, the region check (Settings.region_check) says why the bake goes on.
    target, worst = p.get("shot_target", -1.0), p.get("region_error", -1.0)
    if target is not None and worst is not None and target > 0 and worst >= 0 and not p.get("done"):
        line += f", going on to {100.0 * target:.2f}%: the worst-lit regions are ~{100.0 * worst:.0f}% short"
    return line


def images_line(sizes, atlas=0):
    """The report's line on the lightmap images: how many, of which size, how full (sizes:
    (width, height, texels used) of each; atlas: the Atlas Size edge, 0 = sized per page)."""
    if not sizes:
        return "no lightmap images"
    area = sum(w * h for w, h, _ in sizes)
    used = sum(u for _, _, u in sizes) / max(area, 1)
    edges = sorted({(w, h) for w, h, _ in sizes}, reverse=True)
    shown = ", ".join(f"{w}x{h}" for w, h in edges[:4]) + (", ..." if len(edges) > 4 else "")
    kind = f"atlas {atlas}x{atlas}" if atlas else "sized per page"
    return (f"lightmap images: {len(sizes)} ({kind}; {shown}), {area * 16 / 2 ** 20:.0f} MiB as RGBA32F, "
            f"{used:.0%} of their texels used")
