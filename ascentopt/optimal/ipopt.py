"""Ipopt's statuses as ascentopt reads them."""

from __future__ import annotations

#: Ipopt statuses of a converged NLP (an optimum on the mesh, whatever its re-integration says)
CONVERGED_STATUSES = frozenset({"Solve_Succeeded", "Solved_To_Acceptable_Level"})
