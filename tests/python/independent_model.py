# SPDX-License-Identifier: BSD-3-Clause
"""The scenario semantics of docs/scenario-format.md written again in NumPy,
independently of pilqr's C++ code: dynamics, integrators, costs, potential.
Used to re-check what `pilqr solve` reports. Everything is batched over a
leading axis so that finite-difference gradients cost one vectorized rollout."""

import numpy as np
import yaml


def unicycle(x, u, params):
    px, py, th, v = x.T
    return np.stack([v * np.cos(th), v * np.sin(th), u[:, 0], u[:, 1]], axis=1)


def bicycle(x, u, params):
    L = params.get("wheelbase", 2.5)
    px, py, th, v = x.T
    return np.stack([v * np.cos(th), v * np.sin(th), v * np.tan(u[:, 0]) / L, u[:, 1]], axis=1)


def double_integrator(x, u, params):
    return np.stack([x[:, 2], x[:, 3], u[:, 0], u[:, 1]], axis=1)


def quadrotor6d(x, u, params):
    phi, th, psi = x[:, 3], x[:, 4], x[:, 5]
    vb, p, q, r = u[:, 0:3], u[:, 3], u[:, 4], u[:, 5]
    cf, sf, ct, st, cp, sp = np.cos(phi), np.sin(phi), np.cos(th), np.sin(th), np.cos(psi), np.sin(psi)
    # R = Rz(psi) Ry(theta) Rx(phi), written out.
    R = np.empty((x.shape[0], 3, 3))
    R[:, 0] = np.stack([cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf], axis=1)
    R[:, 1] = np.stack([sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf], axis=1)
    R[:, 2] = np.stack([-st, ct * sf, ct * cf], axis=1)
    pdot = np.einsum("bij,bj->bi", R, vb)
    tt = st / ct
    rates = np.stack([p + sf * tt * q + cf * tt * r, cf * q - sf * r, (sf * q + cf * r) / ct], axis=1)
    return np.concatenate([pdot, rates], axis=1)


MODELS = {"unicycle": (unicycle, 4, 2, 2), "bicycle": (bicycle, 4, 2, 2),
          "double_integrator": (double_integrator, 4, 2, 2), "quadrotor6d": (quadrotor6d, 6, 6, 3)}


# What this model writes again: the tracking cost, `proximity` couplings, and (independent_constraints.py) bounds,
# min_distance, obstacle and halfplane constraints.
KNOWN_CONSTRAINTS = {"min_distance", "obstacle", "halfplane"}


def covers(path):
    """True when the scenario uses only what this model (and independent_constraints.py) writes again; a road
    scene (a map, routes, agent cost terms, footprint couplings, road or polygon constraints) is re-checked by
    tests/python/test_driving_scenarios.py instead (its certificate, and its closed loop by driving_checks.py)."""
    with open(path) as f:
        doc = yaml.safe_load(f)
    if "map" in doc or any(a.get("costs") or a.get("route") for a in doc["agents"]):
        return False
    if any(c.get("type", "proximity") != "proximity" for c in doc.get("couplings") or []):
        return False
    return all(c["type"] in KNOWN_CONSTRAINTS for c in doc.get("constraints") or [])


def weight(entry, n):
    m = np.array(entry, dtype=float)
    return np.diag(m) if m.ndim == 1 else m


class Agent:
    def __init__(self, spec):
        self.name = spec["name"]
        self.f, self.nx, self.nu, self.pos_dim = MODELS[spec["dynamics"]]
        self.params = spec.get("params") or {}
        self.x0 = np.array(spec["x0"], dtype=float)
        self.goal = np.array(spec["goal"], dtype=float)
        self.u_ref = np.array(spec.get("u_ref", [0.0] * self.nu), dtype=float)
        self.Q = weight(spec["Q"], self.nx)
        self.R = weight(spec["R"], self.nu)
        self.Qf = weight(spec["Qf"], self.nx) if "Qf" in spec else self.Q


class Scenario:
    def __init__(self, path):
        with open(path) as f:
            doc = yaml.safe_load(f)
        self.dt = float(doc["dt"])
        self.K = int(doc["horizon"])
        self.integrator = doc.get("integrator", "rk4")
        self.agents = [Agent(a) for a in doc["agents"]]
        names = [a.name for a in self.agents]
        # One term per coupling entry and unordered pair: (i, j, d_prox, w_i, w_j).
        self.pairs = []
        for c in doc.get("couplings") or []:
            members = range(len(names)) if c["agents"] == "all" else [names.index(n) for n in c["agents"]]
            members = sorted(members)
            w = c["weight"]
            for a in range(len(members)):
                for b in range(a + 1, len(members)):
                    i, j = members[a], members[b]
                    wi = w[names[i]] if isinstance(w, dict) else w
                    wj = w[names[j]] if isinstance(w, dict) else w
                    self.pairs.append((i, j, float(c["d_prox"]), float(wi), float(wj)))

    def step(self, agent, x, u):
        """One zero-order-hold step for a batch of states (B, nx) and controls (B, nu)."""
        f, h = lambda s: agent.f(s, u, agent.params), self.dt
        if self.integrator == "euler":
            return x + h * f(x)
        k1 = f(x)
        k2 = f(x + 0.5 * h * k1)
        k3 = f(x + 0.5 * h * k2)
        k4 = f(x + h * k3)
        return x + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)

    def rollout(self, agent, U):
        """States (B, K+1, nx) of one agent for controls (B, K, nu)."""
        B = U.shape[0]
        X = np.empty((B, self.K + 1, agent.nx))
        X[:, 0] = agent.x0
        for k in range(self.K):
            X[:, k + 1] = self.step(agent, X[:, k], U[:, k])
        return X

    def pair_dim(self, i, j):
        return 3 if self.agents[i].pos_dim == 3 and self.agents[j].pos_dim == 3 else 2

    def proximity(self, i, j, d_prox, Xi, Xj):
        """Unweighted sum over k < K of (d - d_prox)^2 inside d_prox, batched (B,)."""
        dim = self.pair_dim(i, j)
        d = np.linalg.norm(Xi[:, : self.K, :dim] - Xj[:, : self.K, :dim], axis=2)
        return np.sum(np.where(d < d_prox, (d - d_prox) ** 2, 0.0), axis=1)

    def tracking(self, agent, X, U):
        e = X[:, : self.K] - agent.goal
        v = U - agent.u_ref
        stage = np.einsum("bki,ij,bkj->b", e, agent.Q, e) + np.einsum("bki,ij,bkj->b", v, agent.R, v)
        eK = X[:, self.K] - agent.goal
        return self.dt * stage + np.einsum("bi,ij,bj->b", eK, agent.Qf, eK)

    def agent_cost(self, i, Xs, Us):
        """J_i for batched per-agent trajectories Xs[a] (B, K+1, nx_a), Us[a]."""
        J = self.tracking(self.agents[i], Xs[i], Us[i])
        for (a, b, dp, wa, wb) in self.pairs:
            if i == a:
                J = J + self.dt * wa * self.proximity(a, b, dp, Xs[a], Xs[b])
            elif i == b:
                J = J + self.dt * wb * self.proximity(a, b, dp, Xs[a], Xs[b])
        return J

    def potential(self, Xs, Us):
        P = sum(self.tracking(a, Xs[n], Us[n]) for n, a in enumerate(self.agents))
        for (a, b, dp, wa, wb) in self.pairs:
            P = P + self.dt * 0.5 * (wa + wb) * self.proximity(a, b, dp, Xs[a], Xs[b])
        return P

    def min_distance(self, Xs):
        best = np.inf
        for (a, b, dp, wa, wb) in self.pairs:
            dim = self.pair_dim(a, b)
            d = np.linalg.norm(Xs[a][0, : self.K, :dim] - Xs[b][0, : self.K, :dim], axis=1)
            best = min(best, d.min())
        return best
