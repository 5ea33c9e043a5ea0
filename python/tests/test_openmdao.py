"""FlutterComponent: analytic partials agree with OpenMDAO's finite differences, and the mass
optimisation of the example reaches an optimum verified by its constraint and by perturbation."""

import numpy as np
import openmdao.api as om
import pytest

import barchain
from barchain.openmdao import FlutterComponent
import wing_mass_optimisation as example


@pytest.fixture(scope="module")
def coarse(goland):
    return goland.with_values({"analysis.segments": 50})


def test_check_partials_analytic_against_central_differences(coarse):
    prob = om.Problem(reports=False)
    fields = {"s_GJ": "structure.GJ", "s_m": "structure.mass+structure.inertia"}
    prob.model.add_subsystem("f", FlutterComponent(case=coarse, fields=fields, scaled=True, speeds="40:300:4"))
    prob.model.add_subsystem("g", FlutterComponent(case=coarse, fields=["structure.x_cg"], speeds="40:300:4"))
    prob.setup(force_alloc_complex=False)
    prob.set_val("f.s_GJ", 1.1)
    prob.set_val("f.s_m", 0.95)
    prob.run_model()
    data = prob.check_partials(method="fd", form="central", step=1e-5, step_calc="rel", out_stream=None)
    checked = 0
    for path, component in data.items():
        for (of, wrt), entry in component.items():
            exact = entry["J_fwd"]
            fd = entry["J_fd"]
            # The differences resolve the outputs to ~1e-10 relative: with the step 1e-5 a
            # derivative is known to ~1e-4 of the output per unit input (U_D does not depend on
            # the mass at all: its exact derivative is 0 and the differences' is that noise).
            scale = abs(prob.get_val(f"{path}.{of}")[0]) / abs(prob.get_val(f"{path}.{wrt}")[0])
            assert np.allclose(exact, fd, rtol=2e-3, atol=1e-4 * scale), (path, of, wrt, exact, fd)
            checked += 1
    assert checked == 9
    # The outputs are the library's: the same case through barchain.flutter directly.
    direct = barchain.flutter(coarse.with_values({"structure.GJ": 1.1 * coarse.get("structure.GJ"),
                                                 "structure.mass": 0.95 * coarse.get("structure.mass"),
                                                 "structure.inertia": 0.95 * coarse.get("structure.inertia")}), speeds="40:300:4")
    assert prob.get_val("f.flutter_speed")[0] == pytest.approx(direct.flutter.speed_m_s, rel=1e-12)


def test_fd_partials_option_declares_finite_differences(coarse):
    prob = om.Problem(reports=False)
    prob.model.add_subsystem("f", FlutterComponent(case=coarse, fields=["structure.GJ"], speeds="40:300:4", partials="fd"))
    prob.setup()
    prob.run_model()
    fd = prob.compute_totals(of=["f.flutter_speed"], wrt=["f.structure:GJ"])[("f.flutter_speed", "f.structure:GJ")][0, 0]
    exact = barchain.flutter(coarse, speeds="40:300:4", gradient=["structure.GJ"]).gradient["structure.GJ"].flutter_speed_m_s
    assert fd == pytest.approx(exact, rel=1e-3)


def _solve(case, design_speed):
    prob = example.build_problem(case, design_speed)
    prob.setup()
    result = prob.run_driver()
    return prob, result.success


def test_mass_optimisation_reaches_a_verified_optimum(coarse):
    design_speed = 125.0
    prob, ok = _solve(coarse, design_speed)
    assert ok
    s_ei, s_gj = prob.get_val("s_EI")[0], prob.get_val("s_GJ")[0]
    target = example.MARGIN * design_speed
    # The flutter margin is active: the optimiser gave up all the speed it could.
    assert prob.get_val("flutter_speed")[0] == pytest.approx(target, rel=1e-5)
    # Softer bending raises the flutter speed here, so EI sits at its lower bound …
    assert s_ei == pytest.approx(0.7, abs=1e-6)

    def flutter_speed(ei, gj):
        m = 1 - example.BENDING_SHARE - example.TORSION_SHARE + example.BENDING_SHARE * ei + example.TORSION_SHARE * gj
        values = {"structure.EI": ei * coarse.get("structure.EI"), "structure.GJ": gj * coarse.get("structure.GJ"),
                  "structure.mass": m * coarse.get("structure.mass"), "structure.inertia": m * coarse.get("structure.inertia")}
        return barchain.flutter(coarse.with_values(values), speeds="40:300:4").flutter.speed_m_s

    # … and checked by perturbation with fresh analyses: less torsional stiffness breaks the
    # margin, and the feasible move off the bound (stiffer bending, GJ re-solved so that U_F
    # stays on target) costs mass.
    assert flutter_speed(s_ei, s_gj * 0.99) < target
    assert flutter_speed(s_ei, s_gj * 1.01) > target
    ei2 = s_ei + 0.05
    lo, hi = s_gj, 2.0
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if flutter_speed(ei2, mid) < target else (lo, mid)
    gj2 = hi
    mass = lambda ei, gj: example.BENDING_SHARE * ei + example.TORSION_SHARE * gj
    assert mass(ei2, gj2) > mass(s_ei, s_gj)
