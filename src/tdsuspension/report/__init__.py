"""The reproduction report under its earlier name: it is :mod:`tdsuspension.paper.report`."""

__all__ = ["reproduce", "ReproductionResult"]


def __getattr__(name: str):
    if name in __all__:
        from ..paper.report import ReproductionResult, reproduce

        return {"reproduce": reproduce, "ReproductionResult": ReproductionResult}[name]
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
