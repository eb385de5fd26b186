"""One catalogue of what later stages enforce, read by every stage and checked first.

``operations``: every device operation, declared once (arguments, units, ranges, motion,
nominal duration, where it runs, which targets have it). ``constraints``: the rules that code
generation, the generated controllers and the cell would enforce, checked on a library with the
cell's deployment facts, each problem a diagnostic with file, line, element and a fix hint.
``feeds``: which operation arguments a parameter reaches through the calls. ``samples``: inputs
for ``simulate --sample-inputs`` that the operations accept.
"""
