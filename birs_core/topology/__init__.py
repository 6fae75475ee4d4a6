"""The semantic topological map: a directed hypergraph of spaces, its weights and the SBT planner.

``build.build_hypergraph(building, status)`` makes the map, ``weights.compute_weights(graph,
config, now)`` weighs it (``weights_file.load_weights`` reads a weights file) and
``planner.plan(graph, weights, start, goal)`` returns the optimal path and its alternatives.

This package imports nothing itself: importing one light module (``topology.errors``) must not
load the planner's compiled kernels (numba) or scipy. Import from the modules.
"""
