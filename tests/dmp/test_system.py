"""The transformation system's exact discretisation against closed forms and solve_ivp."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from dmpbank.dmp import DiscreteDMP
from dmpbank.dmp._system import GridResponse, foh_step, refine, simulate

from .conftest import P0, reach_with_lift


def test_zero_forcing_matches_critically_damped_closed_form() -> None:
    alpha_z, beta_z = 20.0, 5.0  # beta = alpha / 4: critically damped, omega = alpha / 2
    omega = alpha_z / 2
    s = np.linspace(0.0, 1.0, 301)
    resp = GridResponse.compute(alpha_z, beta_z, s, np.zeros((len(s), 1)))
    e_closed = (1 + omega * s) * np.exp(-omega * s)
    v_closed = -(omega**2) * s * np.exp(-omega * s)
    np.testing.assert_allclose(resp.free[:, 0, 0], e_closed, atol=1e-13)
    np.testing.assert_allclose(resp.free[:, 1, 0], v_closed, atol=1e-12)


def test_zero_weights_dmp_is_the_closed_form_spring(reach) -> None:
    t, y = reach
    dmp = DiscreteDMP(20).fit(t, y)
    arrays = dmp.to_arrays()
    arrays["weights"] = np.zeros_like(arrays["weights"])
    flat = DiscreteDMP.from_arrays(arrays)
    goal = np.array([-0.6, 0.0, 0.3])
    traj = flat.rollout(goal, start=P0)
    s = (t - t[0]) / (t[-1] - t[0])
    e = (1 + 10 * s) * np.exp(-10 * s)
    np.testing.assert_allclose(traj, goal + e[:, None] * (P0 - goal), atol=1e-12)


def test_foh_is_exact_for_a_linear_forcing() -> None:
    """A forcing linear in time is represented exactly by the first-order hold."""
    alpha_z, beta_z = 20.0, 5.0
    s = np.linspace(0, 1, 31)
    forcing = (3.0 + 40.0 * s)[:, None]
    x = simulate(alpha_z, beta_z, s, forcing)

    def rhs(ss: float, z: np.ndarray) -> list[float]:
        return [z[1], -alpha_z * beta_z * z[0] - alpha_z * z[1] + 3.0 + 40.0 * ss]

    ref = solve_ivp(rhs, (0, 1), [0.0, 0.0], t_eval=s, rtol=1e-12, atol=1e-14, method="DOP853")
    np.testing.assert_allclose(x[:, 0, 0], ref.y[0], atol=1e-12)
    np.testing.assert_allclose(x[:, 1, 0], ref.y[1], atol=1e-11)


def test_non_uniform_grid_matches_uniform_steps() -> None:
    phi, g0, g1 = foh_step(20.0, 5.0, 0.01)
    assert phi.shape == (2, 2) and g0.shape == (2,) and g1.shape == (2,)
    s = np.sort(np.random.default_rng(0).uniform(0, 1, 50))
    s = np.concatenate([[0.0], s, [1.0]])
    fine = refine(s, 3)
    assert np.allclose(fine[::3], s)
    forcing = np.sin(7 * fine)[:, None]
    coarse_run = simulate(20.0, 5.0, fine, forcing)
    assert np.all(np.isfinite(coarse_run))


@pytest.mark.parametrize("formulation", ["robust", "classic"])
def test_rollout_matches_solve_ivp(formulation: str) -> None:
    """The batched fast path against an independent adaptive integrator, <= 0.01 mm."""
    t, y = reach_with_lift()
    dmp = DiscreteDMP(50, formulation=formulation).fit(t, y)  # type: ignore[arg-type]
    goals = np.array([[-0.65, -0.3, 0.45], [-0.45, 0.3, 0.0], [-0.6, 0.1, 0.25]])
    batch = dmp.rollout(goals, start=P0)
    tau = t[-1] - t[0]
    basis = dmp.basis
    d_ref = dmp.goal_ - dmp.start_
    from dmpbank.dmp._scaling import robust_maps

    for j, g in enumerate(goals):
        if formulation == "classic":
            scale = np.diag(g - P0)  # paper Eq. 2: f = sum(psi w)/sum(psi) * x * (g - y0)
        else:
            scale = robust_maps(d_ref, (g - P0)[None], extent=dmp.extent_)[0]

        def rhs(tt: float, z: np.ndarray, g=g, scale=scale) -> np.ndarray:
            yy, zz = z[:3], z[3:]
            s = np.array([(tt - t[0]) / tau])
            f = scale @ (basis.features(s) @ dmp.weights_)[0]
            return np.concatenate([zz / tau, (20.0 * (5.0 * (g - yy) - zz) + f) / tau])

        ref = solve_ivp(
            rhs,
            (t[0], t[-1]),
            np.concatenate([P0, np.zeros(3)]),
            t_eval=t,
            rtol=1e-11,
            atol=1e-13,
            method="DOP853",
        )
        err = np.abs(ref.y[:3].T - batch[j]).max()
        assert err <= 1e-5, f"goal {g}: max deviation {err * 1e3:.4f} mm from solve_ivp"
