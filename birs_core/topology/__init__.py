"""The semantic topological map: a directed hypergraph of spaces, its weights and the SBT planner."""
