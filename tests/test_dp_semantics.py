"""The DP engine's semantics: the level-set final-state set, the scaled ``big``, and the kernel cache."""

import json
import os
import re
import subprocess
import sys
import textwrap
from pathlib import Path

import numba as nb
import numpy as np
import pytest

from dp import DP, UniformGrid
from dp import kernels

REPO = Path(__file__).resolve().parent.parent


@nb.njit
def steer(k, x, data, params, x_next, cost):
    """x' = x + u, u on the grid u_lo + j du (j < n), cost scale u^2."""
    u_lo, du, n, scale = params[0], params[1], int(params[2]), params[3]
    for j in range(n):
        u = u_lo + j * du
        x_next[j, 0] = x[0] + u
        cost[j] = scale * u * u


STAGES, X0, TARGET, HALF = 20, 0.1, 0.5, 0.004
# the discrete optimum: sum u = 0.396 (to the set's near edge) in 20 steps of 0.019 or 0.020
DISCRETE_OPTIMUM = 16 * 0.020**2 + 4 * 0.019**2


def steer_problem(n_points, scale=1.0, big=None):
    grid = UniformGrid(0.0, 1.0, n_points)
    return grid, DP(grid, steer, np.full(STAGES, 201), None, np.array([-0.1, 0.001, 201, scale]), big=big)


def test_level_set_treats_a_narrow_final_set_without_the_penalty_leak():
    grid, prob = steer_problem(61)
    exact = prob.solve(X0, np.zeros(grid.n), final_set=(TARGET - HALF, TARGET + HALF))
    assert TARGET - HALF - 1e-12 <= exact.x[-1, 0] <= TARGET + HALF + 1e-12
    assert DISCRETE_OPTIMUM - 1e-12 <= exact.total_cost <= 1.01 * DISCRETE_OPTIMUM
    assert exact.level_set.shape == (STAGES + 1, grid.n) and exact.level_set[0, grid.nearest(X0)] <= 0
    # the same set as inf in J_N: the interpolation leaks the penalty (more than 10 % on this grid)
    leaky = prob.solve(X0, np.where(np.abs(grid.values - TARGET) <= HALF, 0.0, np.inf))
    assert leaky.total_cost > 1.1 * DISCRETE_OPTIMUM
    # a finer grid brings the level-set answer to the discrete optimum
    grid, fine = steer_problem(601)
    sol = fine.solve(X0, np.zeros(grid.n), final_set=(TARGET - HALF, TARGET + HALF))
    assert sol.total_cost == pytest.approx(DISCRETE_OPTIMUM, rel=1e-3)


def test_level_set_with_pruning_and_policy_forward():
    grid, prob = steer_problem(61)
    k = np.arange(STAGES)
    bounds = np.column_stack([X0 - 0.1 * k, X0 + 0.1 * k])
    free = prob.solve(X0, np.zeros(grid.n), final_set=(TARGET - HALF, TARGET + HALF))
    pruned = prob.solve(X0, np.zeros(grid.n), bounds, final_set=(TARGET - HALF, TARGET + HALF))
    assert pruned.total_cost == pytest.approx(free.total_cost, rel=1e-12)
    policy = prob.solve(X0, np.zeros(grid.n), final_set=(TARGET - HALF, TARGET + HALF), forward="policy")
    assert TARGET - HALF - 1e-12 <= policy.x[-1, 0] <= TARGET + HALF + 1e-12
    assert DISCRETE_OPTIMUM - 1e-12 <= policy.total_cost <= 1.05 * free.total_cost


@nb.njit
def steer_and_idle(k, x, data, params, x_next, cost):
    """Dimension 0 as :func:`steer`; dimension 1 moves by -1, 0, +1 grid steps (params[4]) at a cost per move."""
    u_lo, du, n, scale, step1 = params[0], params[1], int(params[2]), params[3], params[4]
    u = 0
    for j in range(n):
        u0 = u_lo + j * du
        for m in range(3):
            x_next[u, 0] = x[0] + u0
            x_next[u, 1] = x[1] + (m - 1) * step1
            cost[u] = scale * u0 * u0 + abs(m - 1) * 1.0
            u += 1


def test_level_set_in_2d_equals_1d_when_the_second_state_stays():
    grid, prob = steer_problem(61)
    one = prob.solve(X0, np.zeros(grid.n), final_set=(TARGET - HALF, TARGET + HALF))
    grids = (grid, UniformGrid(0.0, 1.0, 5))
    two = DP(grids, steer_and_idle, np.full(STAGES, 3 * 201), None, np.array([-0.1, 0.001, 201, 1.0, 0.25]),
             controls=(201, 3)).solve((X0, 0.5), np.zeros((61, 5)), final_set=((TARGET - HALF, TARGET + HALF), None))
    assert two.total_cost == one.total_cost
    np.testing.assert_array_equal(two.u_inputs[:, 0], one.u)
    assert np.all(two.u_inputs[:, 1] == 1) and np.all(two.x[:, 1] == 0.5)


def test_default_big_scales_with_the_costs_and_a_fixed_one_does_not():
    """Multiplying every cost by 1e8 multiplies the optimum by 1e8 and keeps the controls with the scaled default;
    with a fixed big the infeasible edge weighs differently and the optimum moves."""
    grid = UniformGrid(0.0, 1.0, 61)
    j_terminal = np.where(np.abs(grid.values - TARGET) <= HALF, 0.0, np.inf)
    a, b = (steer_problem(61, scale)[1].solve(X0, j_terminal) for scale in (1.0, 1e8))
    np.testing.assert_array_equal(a.u, b.u)
    assert b.total_cost == pytest.approx(1e8 * a.total_cost, rel=1e-9)
    # the default: 1e3 x (largest finite |J_N| + the stages' largest sampled |cost|): here 20 x 0.1^2
    assert a.big == pytest.approx(1e3 * STAGES * 0.1**2, rel=1e-9)
    assert b.big == pytest.approx(1e8 * a.big, rel=1e-12)
    fixed = [steer_problem(61, scale, 1e9)[1].solve(X0, j_terminal) for scale in (1.0, 1e8)]
    assert not np.array_equal(fixed[0].u, fixed[1].u)


def _write_caller(path, module, callee):
    """A transition module at ``path`` whose transition calls ``callee`` of ``module``."""
    path.write_text(textwrap.dedent(f"""
        import numba
        from {module} import {callee}

        @numba.njit
        def transition(k, x, data, params, x_next, cost):
            x_next[0, 0] = {callee}(x[0])
            cost[0] = 0.0
    """))


def test_fingerprint_follows_the_transitions_helpers_in_other_files(tmp_path, monkeypatch):
    (tmp_path / "fp_helper.py").write_text("import numba\n@numba.njit\ndef helper(x):\n    return 2.0 * x\n")
    _write_caller(tmp_path / "fp_model.py", "fp_helper", "helper")
    monkeypatch.syspath_prepend(str(tmp_path))
    import fp_model

    before = kernels._fingerprint((fp_model.transition,), "template")
    (tmp_path / "fp_helper.py").write_text("import numba\n@numba.njit\ndef helper(x):\n    return 3.0 * x\n")
    assert kernels._fingerprint((fp_model.transition,), "template") != before
    assert kernels._import_name(fp_model.transition) == ("fp_model", "transition")


def test_fingerprint_follows_the_intrinsics_a_function_calls(tmp_path, monkeypatch):
    # a numba intrinsic (dp.lookup's vector loops) is code generated in Python: editing its file must change the
    # key of the functions that call it (hybrid_block.states_block calls dp.lookup.table_block)
    (tmp_path / "fp_intrinsic.py").write_text(textwrap.dedent("""
        from numba import types
        from numba.extending import intrinsic

        @intrinsic
        def twice(typingctx, x):
            def codegen(context, builder, signature, args):
                return builder.fadd(args[0], args[0])
            return types.float64(types.float64), codegen
    """))
    _write_caller(tmp_path / "fp_caller.py", "fp_intrinsic", "twice")
    monkeypatch.syspath_prepend(str(tmp_path))
    import fp_caller

    before = kernels._fingerprint((fp_caller.transition,), "template")
    (tmp_path / "fp_intrinsic.py").write_text((tmp_path / "fp_intrinsic.py").read_text() + "# edited\n")
    assert kernels._fingerprint((fp_caller.transition,), "template") != before


def test_a_cached_function_recompiles_when_a_function_it_calls_in_another_file_changes(tmp_path):
    """njit_cached: a later process loads the cached machine code only while the callee's file is unchanged (a
    plain numba cache would keep running the old callee: numba's key is the function's own bytecode)."""
    (tmp_path / "dc_helper.py").write_text("import numba\n@numba.njit(cache=True)\ndef helper(x):\n    return x + 1\n")
    (tmp_path / "dc_model.py").write_text(textwrap.dedent("""
        from dp.kernels import njit_cached
        from dc_helper import helper

        @njit_cached()
        def model(x):
            return helper(x) * 10
    """))
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "numba"), "PYTHONPATH": os.pathsep.join(
        [str(tmp_path), str(REPO)])}
    probe = "import dc_model; print(dc_model.model(1), sum(dc_model.model.stats.cache_hits.values()))"

    def run():
        out = subprocess.run([sys.executable, "-c", probe], env=env, capture_output=True, text=True, timeout=120)
        assert out.returncode == 0, out.stderr
        return out.stdout.split()

    assert run() == ["20", "0"]                       # compiled and saved
    assert run() == ["20", "1"]                       # loaded from the cache
    (tmp_path / "dc_helper.py").write_text("import numba\n@numba.njit(cache=True)\ndef helper(x):\n    return x + 2\n")
    assert run() == ["30", "0"]                       # the new callee compiled, not the cached old code
    assert run() == ["30", "1"]


def test_fingerprint_follows_the_templates_own_helpers(tmp_path, monkeypatch):
    # the template imports dp modules (dp.unmanaged, dp.lookup): editing one must make a new kernel module, as
    # editing the template does
    helper = tmp_path / "unmanaged.py"
    helper.write_text("# version 1\n")
    monkeypatch.setattr(kernels, "HELPERS", (helper,))
    before = kernels._fingerprint((steer,), "template")
    helper.write_text("# version 2\n")
    assert kernels._fingerprint((steer,), "template") != before
    monkeypatch.undo()
    imported = re.findall(r"^from dp\.(\w+) import", kernels.TEMPLATE.read_text(), re.MULTILINE)
    assert sorted(h.name for h in kernels.HELPERS) == sorted(f"{m}.py" for m in imported) == ["lookup.py",
                                                                                              "unmanaged.py"]
    assert all(h.exists() for h in kernels.HELPERS)


CACHE_RUN = """
import json, sys, time
t0 = time.perf_counter()
import numpy as np
sys.path.insert(0, {tests!r})
from test_dp_semantics import steer_problem
grid, prob = steer_problem(41)
sol = prob.solve(0.1, np.zeros(grid.n))
k = prob._kernels()
misses = sum(sum(f.stats.cache_misses.values()) for f in (k.backward, k.forward, k.interpolate, k.cost_scale))
print(json.dumps({{"seconds": time.perf_counter() - t0, "misses": misses, "cost": sol.total_cost,
                  "module": k.__file__}}))
"""


@pytest.mark.slow
def test_kernels_are_compiled_once_and_loaded_from_the_cache_by_the_next_process(tmp_path):
    env = dict(os.environ, DP_KERNEL_CACHE=str(tmp_path), PYTHONPATH=str(REPO))
    script = CACHE_RUN.format(tests=str(REPO / "tests"))
    runs = [json.loads(subprocess.run([sys.executable, "-c", script], env=env, capture_output=True, text=True,
                                      check=True).stdout.splitlines()[-1]) for _ in range(2)]
    assert runs[0]["misses"] > 0 and runs[1]["misses"] == 0
    assert runs[0]["cost"] == runs[1]["cost"]
    assert Path(runs[0]["module"]).parent == tmp_path
    print(f"first process {runs[0]['seconds']:.1f} s (compiling), second {runs[1]['seconds']:.1f} s (cached)")


MANGLING = """
import numpy as np, numba as nb
import dp.kernels  # noqa: F401  (names record types by their layout)
for n in range({others}):                      # other record types first: numba's counter moves on
    nb.typeof(np.zeros(1, dtype=[("a", "f8"), ("b", "f8", (n + 3,))]))
print(nb.typeof(np.zeros(1, dtype=[("mode", "i8"), ("levels", "f8", (2,))])).dtype.mangling_args)
"""


def test_a_record_type_has_the_same_symbol_name_in_every_process():
    """numba named record types in compiled code's symbols by a per-process counter, so a third process loading the
    cached code of two processes ran one record type's code on the other's data (the hybrid's block form solved a
    second vehicle as infeasible); named by layout, the name is the same whatever the process compiled before."""
    names = {subprocess.run([sys.executable, "-c", MANGLING.format(others=k)], capture_output=True, text=True,
                            check=True).stdout for k in (0, 3)}
    assert len(names) == 1, names
