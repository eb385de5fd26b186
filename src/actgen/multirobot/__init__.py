"""Several robots in one task: lane binding, per-lane plans, zone occupation, timed runs.

A multi-robot task is an ordinary task activity whose robot lanes (``ur5e``, ``kr6``) are bound
by the cell (``actgen.multicell``) to its robots. The shipped skills run on the role lane
``robot``; ``bind`` instantiates each skill a robot lane calls for that lane, so the executor and
the verifier see two robots as two lifelines. ``plan`` reads each lane's sequence of skill calls
and signals, ``occupancy`` the zones each call's links sweep (``links``: the robot as capsules,
``swept``: along the joint path), ``meeting`` where two robots can touch outside the zones,
``build`` writes such tasks (the shipped demo, the benchmark's larger ones), ``timed`` simulates
them with zone occupation.
"""
