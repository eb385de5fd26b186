"""Servers that expose the skill library to a line's controllers (``actgen serve``).

``actgen.serve.opcua`` is the OPC UA server: every skill, task and recipe a Program (OPC UA
Part 10) that a PLC or MES can start, watch and halt. Servers sit above ``runtime`` and ``sim``:
they drive the same backends ``actgen run`` uses.
"""
