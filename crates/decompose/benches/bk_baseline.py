# PyMaxflow's Boykov-Kolmogorov max-flow on the very grids of benches/dinic.rs (the same
# xorshift64* capacities, so the flows must match to the printed digits): the outside
# baseline for the Dinic benchmark. Only maxflow() is timed, not the graph's construction.
#
#   python3 -m venv /tmp/pmf && /tmp/pmf/bin/pip install PyMaxflow
#   /tmp/pmf/bin/python crates/decompose/benches/bk_baseline.py
#   cargo bench -p decompose --bench dinic
import sys, time, maxflow
M = (1 << 64) - 1
class XS:
    def __init__(s, seed): s.x = seed
    def f(s):
        x = s.x
        x ^= x >> 12; x ^= (x << 25) & M; x ^= x >> 27
        s.x = x
        return (((x * 0x2545F4914F6CDD1D) & M) >> 11) / float(1 << 53)
INF = 1e18
def lr(side, seed, low=0.5):
    r = XS(seed); g = maxflow.Graph[float](); g.add_nodes(side * side)
    for i in range(side):
        for c in range(side):
            u = i * side + c
            if c + 1 < side:
                w = 1.0 - (1.0 - low) * r.f(); g.add_edge(u, u + 1, w, w)
            if i + 1 < side:
                w = 1.0 - (1.0 - low) * r.f(); g.add_edge(u, u + side, w, w)
        g.add_tedge(i * side, INF, 0.0); g.add_tedge(i * side + side - 1, 0.0, INF)
    return g
def term(side, seed):
    r = XS(seed); g = maxflow.Graph[float](); g.add_nodes(side * side)
    for i in range(side):
        for c in range(side):
            u = i * side + c
            if c + 1 < side:
                w = 1.0 - 0.5 * r.f(); g.add_edge(u, u + 1, w, w)
            if i + 1 < side:
                w = 1.0 - 0.5 * r.f(); g.add_edge(u, u + side, w, w)
            a = 2.0 * r.f(); b = 2.0 * r.f(); g.add_tedge(u, a, b)
    return g
for name, make in [
    ("316x316 left-right, capacities in (0, 1]", lambda: lr(316, 0xbb67ae8584caa73b, 0.0)),
    ("316x316 left-right, capacities in (0.5, 1]", lambda: lr(316, 0x9e3779b97f4a7c15)),
    ("316x316 terminal arcs", lambda: term(316, 0x6a09e667f3bcc909)),
]:
    g = make()
    t = time.perf_counter(); f = g.maxflow(); dt = time.perf_counter() - t
    print(f"pymaxflow bk, {name}: {dt:.3f} s, flow {f:.6f}")
