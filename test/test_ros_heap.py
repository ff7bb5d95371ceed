"""mbcbf.ros.heap.freeze_heap: what the node built at start-up leaves the collector's oldest generation."""
import gc
import os

from mbcbf.ros.heap import freeze_heap

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


class Node:  # a tracked object, like the node's start-up state
    pass


def test_frozen_objects_are_no_longer_walked_by_a_full_collection():
    keep = [Node() for _ in range(1000)]
    gc.collect()  # survivors move to the oldest generation
    oldest = {id(o) for o in gc.get_objects(generation=2)}
    assert all(id(o) in oldest for o in keep)
    try:
        count = freeze_heap()
        assert count >= len(keep)
        oldest = {id(o) for o in gc.get_objects(generation=2)}
        assert not any(id(o) in oldest for o in keep)  # a gen-2 collection no longer traverses them
        later = [Node() for _ in range(10)]
        gc.collect()
        oldest = {id(o) for o in gc.get_objects(generation=2)}
        assert all(id(o) in oldest for o in later)  # objects made afterwards are collected as before
    finally:
        gc.unfreeze()  # the rest of the test session collects as usual
    assert gc.get_freeze_count() == 0


def test_garbage_made_after_the_freeze_is_still_freed():
    try:
        freeze_heap()
        a, b = Node(), Node()
        a.other, b.other = b, a  # a cycle: only the cyclic collector frees it
        ids = {id(a), id(b)}
        del a, b
        gc.collect()
        assert not ids & {id(o) for o in gc.get_objects()}
    finally:
        gc.unfreeze()


def test_the_filter_node_freezes_its_heap_after_its_warm_up_and_before_it_spins():
    with open(os.path.join(ROOT, "nodes", "safety_filter")) as f:
        source = f.read()
    main = source[source.index('if __name__ == "__main__":'):]
    assert main.index("SafetyFilterNode()") < main.index("freeze_heap()") < main.index("rospy.spin()")
