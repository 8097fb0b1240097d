"""Reports: a small document model rendered as Markdown and self-contained HTML, and the demo report."""

from .document import Document, Table

__all__ = ["Document", "Table", "build_demo"]


def __getattr__(name):
    # The demo pulls in matplotlib and SymPy; load it only when asked for.
    if name == "build_demo":
        from .demo import build_demo

        return build_demo
    raise AttributeError(f"module 'subdiv.report' has no attribute {name!r}")
