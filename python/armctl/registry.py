"""The controllers the front end knows, in one table: ``REGISTRY = {name: ControllerSpec}``.

Every place above the bindings that needs to know something about a controller (which compiled
class runs it, which NumPy class checks it, its presets, its network, which metrics and figures
apply, how it is labelled and coloured) reads it here, so a new controller is one entry in this
table (beside its C++ header, its law in the reference, the bindings' registry and its tests).

The classes are named, not imported: ``core_params(n)`` and friends resolve them in
``armctl_core`` or ``armctl.reference`` when called, so importing this module needs neither.
"""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class ControllerSpec:
    """What the front end knows about one controller.

    Attributes:
        name: the name used everywhere (``armctl.simulate("fv")``, ``--controller fv``).
        label: short display name ("FV", "PD + gravity").
        title: display name with its source ("FV (sec. 3.2)").
        colour: matplotlib colour of its curves and markers.
        core_params / core_controller: names of its bound classes in ``armctl_core``; for a
            controller with an RBF network they are templates indexed by the node count N
            (``FVParams_[7]``), else plain classes.
        reference_params / reference_controller: names of its classes in ``armctl.reference``.
        network_inputs: inputs of its RBF network (8 for backstepping's Z, 4 for FV's);
            None when it has no network (then ``n_nodes`` does not apply).
        initial: its initial adaptive estimates and their defaults (``initial=`` of
            :func:`armctl.simulate`); ``W_hat0`` (N, 2) is accepted too when it has a network
            and names it in ``initial_arrays``.
        presets: the named parameter presets it offers beyond the paper's design, each the name
            of a class method of both params classes taking ``(dt, params)`` (core) or
            ``(dt, **fields)`` (reference): FV's ``"hardened"`` (docs/REALTIME.md).
        estimates: internals holding its adaptive estimates (final values and their changes
            are metrics).
        extra_metrics: names of the controller-specific metrics of
            :func:`armctl.metrics.run_metrics` that apply ("nn_approximation" for
            backstepping's Fig. 6, "mu_bar_le_a_phi_fraction" for FV's Fig. 12).
        figures: which figure set of :func:`armctl.plots.figure_specs` it draws: "bs" (the
            paper's Figs. 3-8), "fv" (Figs. 9-13) or "basic" (states and torque).
        in_paper: whether the paper has it (sec. 3); the baselines and ``zero`` are ours.
    """

    name: str
    label: str
    title: str
    colour: str
    core_params: str | None
    core_controller: str
    reference_params: str | None
    reference_controller: str
    network_inputs: int | None = None
    initial: dict = field(default_factory=dict)
    initial_arrays: tuple = ()
    presets: tuple = ()
    estimates: tuple = ()
    extra_metrics: tuple = ()
    figures: str = "basic"
    in_paper: bool = False

    @property
    def has_network(self) -> bool:
        return self.network_inputs is not None

    def core_params_class(self, n_nodes: int | None = None):
        """The bound params class (``FVParams_[n_nodes]`` for a networked controller)."""
        return self._core(self.core_params, n_nodes)

    def core_controller_class(self, n_nodes: int | None = None):
        """The bound controller class (``FVController_[n_nodes]`` for a networked one)."""
        return self._core(self.core_controller, n_nodes)

    def _core(self, name, n_nodes):
        import armctl_core as core

        if not self.has_network:
            return getattr(core, name)
        table = getattr(core, name + "_")
        if n_nodes not in table:
            raise ValueError(f"n_nodes: the core is built for N in {core.NODE_COUNTS}, "
                             f"got {n_nodes}")
        return table[n_nodes]

    def reference_params_class(self):
        from armctl import reference as R

        return getattr(R, self.reference_params)

    def reference_controller_class(self):
        from armctl import reference as R

        return getattr(R, self.reference_controller)


def _specs() -> dict[str, ControllerSpec]:
    specs = (
        ControllerSpec(
            "backstepping", "backstepping", "backstepping (sec. 3.1)", "tab:blue",
            "BacksteppingParams", "BacksteppingController",
            "BacksteppingParams", "BacksteppingController", network_inputs=8,
            initial={"theta_hat0": 0.0}, initial_arrays=("W_hat0",),
            estimates=("theta_hat", "W_norm"), extra_metrics=("nn_approximation",),
            figures="bs", in_paper=True),
        ControllerSpec(
            "fv", "FV", "FV (sec. 3.2)", "tab:red", "FVParams", "FVController",
            "FVParams", "FVController", network_inputs=4,
            initial={"a_hat0": 0.5, "theta_hat0": 0.5}, presets=("hardened",),
            estimates=("a_hat", "theta_hat"), extra_metrics=("mu_bar_le_a_phi_fraction",),
            figures="fv", in_paper=True),
        ControllerSpec("zero", "zero torque", "zero torque", "k", None, "ZeroController",
                       None, "ZeroController"),
        # the baselines (not in the paper; docs/STUDIES.md): no network, nothing adapted
        ControllerSpec("pd", "PD + gravity", "PD + gravity", "tab:gray", "PDParams",
                       "PDController", "PDParams", "PDController"),
        ControllerSpec("computed_torque", "computed torque", "computed torque", "tab:brown",
                       "ComputedTorqueParams", "ComputedTorqueController",
                       "ComputedTorqueParams", "ComputedTorqueController"),
    )
    return {s.name: s for s in specs}


#: Every controller of the front end, by name, in the order help texts list them.
REGISTRY: dict[str, ControllerSpec] = _specs()
#: Their names.
CONTROLLERS = tuple(REGISTRY)
#: The controllers of the paper (sec. 3).
PAPER_CONTROLLERS = tuple(n for n, s in REGISTRY.items() if s.in_paper)
#: The baselines: controllers with gains but neither a network nor adaptation.
BASELINES = tuple(n for n, s in REGISTRY.items()
                  if not s.in_paper and s.core_params is not None)
#: Colour of the hardened FV, a preset drawn as its own curve.
PRESET_COLOURS = {("fv", "hardened"): "tab:green"}


def spec(name: str) -> ControllerSpec:
    """The spec of a controller; ValueError naming ``controller`` when unknown."""
    try:
        return REGISTRY[name]
    except (KeyError, TypeError):
        raise ValueError(f"controller: expected one of {', '.join(CONTROLLERS)}, "
                         f"got {name!r}") from None


def run_names() -> tuple:
    """Every name a study may run: each controller, and ``<controller>:<preset>`` for each
    of its presets (``"fv:hardened"``)."""
    return tuple(n for name, s in REGISTRY.items()
                 for n in (name, *(f"{name}:{p}" for p in s.presets)))


def split_preset(text: str) -> tuple[str, str | None]:
    """``"fv:hardened"`` -> ``("fv", "hardened")``, ``"pd"`` -> ``("pd", None)``; ValueError
    naming ``controllers`` for an unknown controller or preset."""
    if not isinstance(text, str) or text not in run_names():
        raise ValueError(f"controllers: unknown controller {text!r} "
                         f"(known: {', '.join(run_names())})")
    name, _, preset = text.partition(":")
    return name, preset or None


def label(name: str) -> str:
    """Short display name of a controller (its own name when unknown)."""
    base, _, preset = name.partition(":")
    s = REGISTRY.get(base)
    return (s.label + (f" {preset}" if preset else "")) if s is not None else name


def colour(name: str) -> str:
    """Colour of a controller or ``controller:preset`` (black when unknown)."""
    base, _, preset = name.partition(":")
    if preset:
        return PRESET_COLOURS.get((base, preset), "k")
    s = REGISTRY.get(base)
    return s.colour if s is not None else "k"


def title(name: str) -> str:
    """Display name with its source (its own name when unknown)."""
    s = REGISTRY.get(name)
    return s.title if s is not None else name
