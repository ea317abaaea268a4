#!/usr/bin/env python3
"""Google Benchmark JSON -> a Markdown report: command, machine, table, and the ratios that the
issues' targets name (every ratio is between rows of this one run)."""
import json, sys

path, cmd = sys.argv[1], sys.argv[2]
d = json.load(open(path))
ctx = d["context"]
rows = [b for b in d["benchmarks"] if b.get("run_type", "iteration") == "iteration"]
print(f"# Benchmark `{path.split('/')[-1][:-5]}`\n")
print(f"Command: `{cmd}`\n")
cpu = f"{ctx.get('num_cpus')} x {ctx.get('mhz_per_cpu')} MHz"
print(f"Machine: {ctx.get('host_name')}, {cpu}, caches {[c['size'] for c in ctx.get('caches', [])]}, "
      f"load average {ctx.get('load_avg')}, {ctx.get('date')}, build {ctx.get('library_build_type')}\n")
print("| benchmark | real time | unit | items/s | counters |\n| --- | --- | --- | --- | --- |")
by = {}
for b in rows:
    by[b["name"]] = b
    extra = {k: v for k, v in b.items() if k not in ("name", "family_index", "per_family_instance_index", "run_name", "run_type",
             "repetitions", "repetition_index", "threads", "iterations", "real_time", "cpu_time", "time_unit", "items_per_second", "label")}
    ips = b.get("items_per_second")
    print(f"| {b['name']} | {b['real_time']:.3f} | {b['time_unit']} | {'' if ips is None else f'{ips/1e6:.2f} M'} | "
          f"{', '.join(f'{k}={v:g}' for k, v in extra.items())} {b.get('label', '')} |")

def ips(prefix):
    for n, b in by.items():
        if n.startswith(prefix) and "items_per_second" in b:
            return b["items_per_second"]
    return None

def ms(name):
    b = by.get(name)
    if not b:
        return None
    scale = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[b["time_unit"]]
    return b["real_time"] * scale

print()
g, e, c = ips("BM_GridLookupWithGradient/"), ips("BM_EmbreeExactClosest"), ips("BM_CgalAabbSquaredDistance")
gm = ips("BM_GridLookupWithGradientMotion/threads:2")
if gm:
    print(f"- Grid lookup with gradient, motion-shaped queries [64,196,22,3], 2 threads: {gm/1e6:.1f} M points/s "
          f"(target >= 50 M points/s: {'met' if gm >= 50e6 else 'NOT met'}).")
if g:
    print(f"- Grid lookup with gradient, uniformly random points over the 24 MB grid, 2 threads: {g/1e6:.1f} M points/s.")
    if e: print(f"- Grid (random points) / exact Embree closest point (random points, 1 thread): {g/e:.0f}x.")
    if c: print(f"- Grid (random points) / CGAL AABB tree squared distance (random points, 1 thread): {g/c:.0f}x.")
    raw, rawm = ips("BM_GridLookupRaw/"), ips("BM_GridLookupRawMotion")
    if raw: print(f"- Raw trilinear kernel (value + gradient, 1 thread, no autograd), random points: {raw/1e6:.1f} M points/s.")
    if rawm: print(f"- Raw trilinear kernel, motion-shaped points: {rawm/1e6:.1f} M points/s.")
    many = ips("BM_GridLookupManyMotion")
    if many and rawm:
        print(f"- Batched kernel (lookup_many, what sdf_lookup calls), motion-shaped points, 1 thread: {many/1e6:.1f} M points/s, "
              f"{many/rawm:.1f}x the per-point kernel in the same run.")
loads = {n: ms(f"BM_LoadCheckBakeScene/subdivisions:{n}/scene_check:{c}/iterations:1/real_time") for n, c in ((91, 0), (158, 0), (290, 0))}
full = ms("BM_LoadCheckBakeScene/subdivisions:290/scene_check:1/iterations:1/real_time")
if full is not None:
    print(f"- Load, check and bake one mesh of 1.01 M triangles as `scene check` does (self-intersections, full SDF): {full/1000:.1f} s "
          f"(target <= 10 s: {'met' if full <= 10000 else 'NOT met'}).")
if all(v is not None for v in loads.values()):
    per = [loads[n] / t for n, t in ((91, 0.0994), (158, 0.2996), (290, 1.0092))]
    print(f"- Load and bake for goal compilation at 0.1 / 0.3 / 1.0 M triangles: {loads[91]/1000:.2f} / {loads[158]/1000:.2f} / "
          f"{loads[290]/1000:.2f} s, i.e. {per[0]/1000:.1f} / {per[1]/1000:.1f} / {per[2]/1000:.1f} s per million (linear when equal).")
for t in (2, 1):
    v = ms(f"BM_BakeSdf_100k_2cm/{t}/iterations:2/real_time")
    if v is not None:
        print(f"- SDF bake, 100k triangles, 2 cm voxels over 4 x 3 x 4 m, {t} thread(s): {v/1000:.2f} s"
              + (f" (target <= 2 s on 2 cores: {'met' if v <= 2000 else 'NOT met'})." if t == 2 else "."))
for t, p, cap in ((2, 1, 0), (2, 1, 1), (1, 1, 1), (2, 16, 1), (1, 16, 1)):
    v = ms(f"BM_Generate196/threads:{t}/prompts:{p}/cap:{cap}/real_time")
    if v is None:
        continue
    how = "" if p > 1 or t == 1 else (", capped at 1 intra-op thread (GenerateOptions::single_thread_max_batch = 1)" if cap else ", all threads (default)")
    line = f"- Unconstrained 196-frame generation, {t} thread(s), {p} prompt(s) per call{how}: {v:.0f} ms per call, {v/p:.0f} ms per prompt"
    if t == 2 and p == 1 and not cap:
        line += f" (target <= 150 ms on 2 cores: {'met' if v <= 150 else 'NOT met'})"
    print(line + ".")
for b_ in (1, 32):
    f, fb = ms(f"BM_Decoder/batch:{b_}/backward:0/real_time"), ms(f"BM_Decoder/batch:{b_}/backward:1/real_time")
    if f is not None and fb is not None:
        print(f"- Decoder + R, batch {b_}: forward {f:.1f} ms, forward+backward {fb:.1f} ms ({fb/f:.1f}x).")
parts = {(r, b): ms(f"BM_ControlPassParts/recover:{r}/backward:{b}/threads:1/real_time") for r in (0, 1) for b in (0, 1)}
two = ms("BM_ControlPassParts/recover:1/backward:1/threads:2/real_time")
if all(v is not None for v in parts.values()):
    print(f"- One control pass at batch 1, weights frozen, 1 thread: the decoder's convolutions {parts[(0, 0)]:.2f} ms forward, "
          f"{parts[(0, 1)]:.2f} ms forward+backward; with R {parts[(1, 0)]:.2f} / {parts[(1, 1)]:.2f} ms"
          + (f"; forward+backward with R on 2 threads {two:.2f} ms ({parts[(1, 1)] / two:.2f}x one thread)." if two else "."))
only = {b: ms(f"BM_ControlPassParts/recover:2/backward:{b}/threads:1/real_time") for b in (0, 1)}
if parts[(1, 1)] is not None and all(v is not None for v in only.values()):
    print(f"- The same pass as control runs it (control::decode_joints: only the 67 channels R reads decoded, then R), 1 thread: "
          f"{only[0]:.2f} ms forward, {only[1]:.2f} ms forward+backward ({parts[(1, 1)] / only[1]:.2f}x faster than the whole decode + R).")
for frames in (49, 98):
    lt, mk = ms(f"BM_DilatedConv/mkldnn:0/frames:{frames}/real_time"), ms(f"BM_DilatedConv/mkldnn:1/frames:{frames}/real_time")
    if lt is not None and mk is not None:
        print(f"- The decoder's dilated kernel (128 channels, dilation 9) at batch 1 and {frames} frames, forward+backward, 1 thread: "
              f"oneDNN {mk:.3f} ms, libtorch's native path {lt:.3f} ms ({lt/mk:.2f}x; model/conv1d.hpp takes oneDNN there).")
for name, what in (("BM_Recover", "R"), ("BM_RigidBones", "Re-boning to fixed lengths"), ("BM_SelfPenetration", "Self-penetration")):
    fused, ref = ms(f"{name}/libtorch:0/real_time"), ms(f"{name}/libtorch:1/real_time")
    if fused is not None and ref is not None:
        print(f"- {what}, one 196-frame motion, forward+backward, 1 thread: fused kernel {fused:.3f} ms, libtorch graph {ref:.3f} ms "
              f"({ref/fused:.0f}x).")
fused, ref = ms("BM_BodyPriors/libtorch:0/real_time"), ms("BM_BodyPriors/libtorch:1/real_time")
if fused is not None and ref is not None:
    print(f"- The bone-length, acceleration, skating and rigidity priors on the room's 160-frame motion, forward+backward, 1 thread: "
          f"fused kernels {fused:.3f} ms, libtorch graphs {ref:.3f} ms ({ref/fused:.1f}x).")
