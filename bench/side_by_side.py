#!/usr/bin/env python3
"""fisx against PyTorch on this machine, side by side: the same networks, batch, frames and
threads, the two programs alternating round by round (timings drift 20-30% within minutes here,
so only interleaved runs compare). Prints the CPU, its vector features and a Markdown table:
median of the rounds' medians per program, PyTorch time / fisx time, that ratio's spread
over the rounds, and the most processor time the hypervisor took from a run (steal, from
/proc/stat): where it is more than a few percent, rerun.

It first times each program's 1024^3 fp32 matrix product (alternating, best of each run, median
over the rounds), the rate a network's products are read against: the table gives fisx's
products per second over a whole iteration as a share of fisx's rate (the rest of an iteration
is the work around the products), and the predictor's mid layers (e2, e3, the gates, d3, d2,
from `fisx bench --ops`) are printed as shares of the rate measured in the same run.

Setup once (about 4 GB): python3 -m venv .venv-torch && .venv-torch/bin/pip install -r bench/requirements.txt
Then, after `cargo build --release`:

    python3 bench/side_by_side.py                 # every predictor and the critic, 3 rounds
    python3 bench/side_by_side.py --isa avx2      # both limited to AVX2 (FISX_ISA, ATEN_CPU_CAPABILITY, ONEDNN_MAX_CPU_ISA)
"""
import argparse
import json
import os
import statistics
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)

# (fisx --model, torch_models.py arguments, batch, frames)
MODELS = {
    "det-conv": (["predictor", "--state", "conv"], 32, 5),
    "det-linear": (["predictor", "--state", "linear"], 32, 5),
    "stoch-conv": (["predictor", "--state", "conv", "--stochastic"], 32, 5),
    "stoch-linear": (["predictor", "--state", "linear", "--stochastic"], 32, 5),
    "critic": (["critic"], 128, None),
}


def cpu():
    name, flags = "unknown CPU", set()
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name") and name == "unknown CPU":
                    name = line.split(":", 1)[1].strip()
                if line.startswith("flags"):
                    flags = set(line.split(":", 1)[1].split())
    except OSError:
        pass
    wanted = ["avx2", "fma", "avx512f", "avx512bw", "avx512vl", "avx512_vnni", "amx_tile", "amx_bf16"]
    return name, [f for f in wanted if f in flags], os.cpu_count()


def cpu_times():
    """(busy, steal) clock ticks of the whole system from /proc/stat, or None."""
    try:
        with open("/proc/stat") as f:
            v = [int(x) for x in f.readline().split()[1:]]
        return v[0] + v[1] + v[2] + v[5] + v[6], v[7]
    except (OSError, ValueError, IndexError):
        return None


def run_lines(cmd, env):
    """The command's JSON lines, and the share of the CPU time it wanted that the hypervisor
    gave to other machines meanwhile (None where unknown)."""
    before = cpu_times()
    out = subprocess.run(cmd, env=env, check=True, capture_output=True, text=True).stdout
    after = cpu_times()
    stolen = None
    if before and after:
        busy, steal = after[0] - before[0], after[1] - before[1]
        stolen = steal / (busy + steal) if busy + steal > 0 else None
    return [json.loads(line) for line in out.splitlines() if line.startswith("{")], stolen


def run_json(cmd, env):
    """The command's last JSON line, and the share of its CPU time stolen (see run_lines)."""
    lines, stolen = run_lines(cmd, env)
    return lines[-1], stolen


# The predictor's mid layers in `fisx bench --ops`, by the start of their names.
MID_LAYERS = ["enc.e2", "enc.e3", "convlstm gates", "dec.d3", "dec.d2"]


def product_rates(a, env):
    """Each program's 1024^3 matrix-product rate (median over the rounds of each run's best),
    and fisx's mid layers as shares of the rate of the same run: {layer: (forward, backward)}
    medians over the rounds."""
    fisx = [a.fisx, "bench", "--ops", "--json", "--threads", str(a.threads), "--iters", "3"]
    torch = [a.python, os.path.join(HERE, "torch_models.py"), "matmul", "--threads", str(a.threads)]
    f_rates, t_rates, shares = [], [], {}
    for r in range(a.rounds):
        for who in (["fisx", "torch"] if r % 2 == 0 else ["torch", "fisx"]):
            lines, _ = run_lines(fisx if who == "fisx" else torch, env)
            rate = next(line["gflops"] for line in lines if line.get("layer") == "matmul")
            (f_rates if who == "fisx" else t_rates).append(rate)
            if who == "fisx":
                for line in lines:
                    mid = next((m for m in MID_LAYERS if line.get("layer", "").startswith(m)), None)
                    if mid:
                        f, b = shares.setdefault(mid, ([], []))
                        f.append(line["forward_gflops"] / rate)
                        b.append(line["backward_gflops"] / rate)
    mid = {m: (statistics.median(f), statistics.median(b)) for m, (f, b) in shares.items()}
    return statistics.median(f_rates), statistics.median(t_rates), mid


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--fisx", default=os.path.join(ROOT, "target", "release", "fisx"))
    p.add_argument("--python", default=os.path.join(ROOT, ".venv-torch", "bin", "python"))
    p.add_argument("--models", default=",".join(MODELS), help="comma-separated, of: " + ", ".join(MODELS))
    p.add_argument("--rounds", type=int, default=3)
    p.add_argument("--iters", type=int, default=10)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--isa", choices=["native", "avx2"], default="native",
                   help="avx2: cap both programs at AVX2 on a wider CPU")
    a = p.parse_args()
    for path, what in [(a.fisx, "cargo build --release"), (a.python, "the setup in this script's help")]:
        if not os.path.exists(path):
            sys.exit(f"{path} not found: run {what} first")
    env = dict(os.environ)
    if a.isa == "avx2":
        env.update(FISX_ISA="avx2", ATEN_CPU_CAPABILITY="avx2", ONEDNN_MAX_CPU_ISA="AVX2")
    name, flags, cores = cpu()
    print(f"CPU: {name}, {cores} cores, flags: {' '.join(flags) or 'none of the vector ones'}; "
          f"kernels: {a.isa}; {a.rounds} alternating rounds of {a.iters} iterations, {a.threads} threads")
    f_rate, t_rate, mid = product_rates(a, env)
    print(f"1024^3 fp32 matrix product: fisx {f_rate:.1f} GFLOP/s, PyTorch {t_rate:.1f} GFLOP/s")
    print("fisx's mid layers as a share of its product rate (forward / backward): " + ", ".join(
        f"{m} {f:.0%} / {b:.0%}" for m, (f, b) in mid.items()))
    rows = []
    for model in a.models.split(","):
        targs, batch, frames = MODELS[model]
        fisx = [a.fisx, "bench", "--json", "--model", model, "--batch", str(batch), "--threads", str(a.threads),
                "--iters", str(a.iters)] + (["--frames", str(frames)] if frames else [])
        torch = [a.python, os.path.join(HERE, "torch_models.py")] + targs + [
            "--batch", str(batch), "--threads", str(a.threads), "--iters", str(a.iters)] + (
            ["--frames", str(frames)] if frames else [])
        f_times, t_times, params, stolen, gflop = [], [], None, [], None
        for r in range(a.rounds):
            # Alternate which program goes first, so neither always runs on a warmer machine.
            order = [("fisx", fisx), ("torch", torch)] if r % 2 == 0 else [("torch", torch), ("fisx", fisx)]
            for who, cmd in order:
                res, st = run_json(cmd, env)
                if st is not None:
                    stolen.append(st)
                (f_times if who == "fisx" else t_times).append(res["iteration_s_median"])
                if who == "fisx":
                    params = (res["params"], params[1] if params else None)
                    gflop = res.get("gemm_gflop_per_iteration")
                else:
                    params = (params[0] if params else None, res["params"])
        ratios = [t / f for f, t in zip(f_times, t_times)]
        fm, tm = statistics.median(f_times), statistics.median(t_times)
        worst = f"{100 * max(stolen):.0f}%" if stolen else "unknown"
        rows.append((model, batch, fm, tm, tm / fm, min(ratios), max(ratios), params, worst, gflop))
    print()
    # Stolen: on a virtual machine, the processor time the hypervisor gave to other machines
    # while a program wanted it, the most of any run; above a few percent the timings measured
    # the neighbours as well.
    # fisx's products: its counted multiply-adds over an iteration's median time, against its
    # 1024^3 rate above; a program as fast as that rate and with nothing but products would
    # take gflop / rate.
    print("| model | batch | fisx (s) | PyTorch (s) | PyTorch / fisx | over the rounds | most stolen in a run "
          "| parameters fisx / PyTorch | fisx products (GFLOP, GFLOP/s, share of its rate) |")
    print("|---|---|---|---|---|---|---|---|---|")
    for model, batch, fm, tm, ratio, lo, hi, (pf, pt), worst, gflop in rows:
        work = f"{gflop:.2f}, {gflop / fm:.0f}, {gflop / fm / f_rate:.0%}" if gflop else "not reported"
        print(f"| {model} | {batch} | {fm:.3f} | {tm:.3f} | {ratio:.2f} | {lo:.2f}-{hi:.2f} | {worst} "
              f"| {pf:,} / {pt:,} | {work} |")


if __name__ == "__main__":
    main()
