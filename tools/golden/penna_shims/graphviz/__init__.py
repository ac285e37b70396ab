"""Stand-in for the graphviz package (penn-a imports it for network drawings, never used here)."""


class Digraph(object):
    def __init__(self, *args, **kwargs):
        raise RuntimeError("graphviz shim: drawing is not supported")
