"""Keep the cyclic garbage collector's pauses out of a node's control loop (issue 20).

CPython's cyclic collector walks every tracked object of the oldest generation on a generation-2
collection.  A node that has imported rospy, numpy, numba and osqp and compiled its kernels holds a large
heap of long-lived objects, and the filter node, which decodes a 500-obstacle array at 50 Hz into fresh
objects, triggers such a collection every few seconds.  Measured in nodes/safety_filter under
``python -m mbcbf.ros.bench --obstacles 500 --obstacles-rate 50`` with gc callbacks: 50-163 ms per
generation-2 collection, the largest gaps between two safe commands (100-180 ms).  :func:`freeze_heap`
moves every object alive after the warm-up into the permanent generation (``gc.freeze``), which the
collector no longer walks: the same collections then took 0.3-0.6 ms.  Objects made later (messages,
obstacles) are still collected as before; only what the node built at start-up is never freed, and it
never would have been.
"""
import gc


def freeze_heap() -> int:
    """Collect once, then freeze every surviving object; call it at the end of a node's start-up (after its
    warm-up), before it spins.  Returns how many objects are frozen."""
    gc.collect()
    gc.freeze()
    return gc.get_freeze_count()
