"""Branch switching at a period doubling: the branch of period-2k orbits born there.

At a period doubling of a branch of period-k orbits a real Floquet
multiplier of the k-period map passes through -1 (docs/nonlinear-dynamics.md
section 3). For the 2k-period map that multiplier is ``(-1)^2 = +1``: the
point is a branch point of the 2k-map, where the period-k branch (a 2k-orbit
too) crosses a branch of genuine period-2k orbits, tangent to the -1
eigenvector ``v`` of the monodromy matrix (a pitchfork: the two phases
``x`` and ``F^k(x)`` of a doubled orbit lie on either side of the period-k
orbit along ``v``).

The switch is the standard one (Seydel 2010, section 5.6; Kuznetsov 2004,
section 10.3): in the scaled unknowns ``u = (x / s, lambda / lambda_s)`` of
:mod:`~airsusp.analysis.continuation`, the direction ``t = (v / s, 0)``,
made orthogonal to the period-k branch's tangent ``t_1``, spans with
``t_1`` the null space of the 2k-map's Jacobian at the branch point. The
predictor is ``u_pd + h t``, corrected onto ``F^{2k}(x) = x`` with
``t . (u - u_pd) = h``: that hyperplane crosses the period-k branch only far
from ``u_pd`` (it is orthogonal to ``t_1``), so the corrector lands on the
doubled branch. A corrected point is accepted as period-2k when
``|F^k(x) - x| / s`` is well above the corrector tolerance; the step is
halved otherwise (at most four times). The new branch is then continued
away from the bifurcation as any other (:func:`~airsusp.analysis.continuation.continue_branch`'s
walk, with its own bifurcations located); its first point is the
bifurcation point itself, where the two branches merge.

References
----------
[1] R. Seydel, Practical Bifurcation and Stability Analysis, 3rd ed.,
    Springer (2010), sections 5.6 (branch switching) and 7.6 (period doubling).
    DOI 10.1007/978-1-4419-1740-9
[2] Yu. A. Kuznetsov, Elements of Applied Bifurcation Theory, 3rd ed.,
    Springer (2004), section 10.3 (continuation of fixed points of maps,
    switching at a flip). DOI 10.1007/978-1-4757-3978-7

The functions are defined in :mod:`airsusp.analysis.continuation` (whose
:func:`~airsusp.analysis.continuation.continue_branch` calls them with
``switch_branches``), and importable from here.
"""

from airsusp.analysis.continuation import (
    DISTINCT_FACTOR,
    doubled_branch,
    flip_vector,
    switch_at_doublings,
)

__all__ = ["DISTINCT_FACTOR", "doubled_branch", "flip_vector", "switch_at_doublings"]
