"""Declaring a node's parameters from the schema, with descriptors, and validating them at start."""

from __future__ import annotations

from rcl_interfaces.msg import ParameterDescriptor

from .params import SCHEMA, ConfigError, load_config, node_schema, validate_node


def _declare(node, name: str, spec, default) -> None:
    desc = ParameterDescriptor(
        name=name, description=spec.description, additional_constraints=f"must be {spec.allowed()}", dynamic_typing=True
    )
    node.declare_parameter(name, default, desc)


def _value(node, name: str, spec, has_default: bool = True):
    """The parameter's value; None when it is unset and nothing gave it a default (then it is missing)."""
    v = node.get_parameter(name).value
    if v is None and not has_default:
        return None
    if spec.kind.endswith("_array"):
        # an empty YAML list arrives as an unset parameter (None) or an empty byte array
        v = [] if v is None else list(v)
    return v


def declare_validated(node, schema_key: str, check=None) -> dict:
    """Declare every parameter of ``schema_key`` on ``node`` (defaults from config/defaults.yaml, or the
    implementation's own schema; overridable by --params-file / -p / parameter_overrides) and return
    the validated values.

    The node's own parameters come first: their selectors (``law``, ``<channel>.mode``) say which
    implementations' parameters are declared next (``params.node_schema``).
    ``check``: the owning package's rule over these values (``params.load_config``'s ``checks``).
    Raises ConfigError naming the parameter and its allowed range.
    """
    defaults = load_config()[schema_key]
    base = SCHEMA[schema_key]
    for name, spec in base.items():
        _declare(node, name, spec, defaults[name])
    values = {name: _value(node, name, spec) for name, spec in base.items()}
    source = f"node {node.get_fully_qualified_name()}"
    for name, spec in node_schema(schema_key, values, source).items():
        if name in base:
            continue
        default = defaults.get(name, spec.default if spec.has_default else None)
        _declare(node, name, spec, default)
        v = _value(node, name, spec, has_default=default is not None)
        if v is not None:  # unset and without a default: validate_node names it as missing
            values[name] = v
    values = validate_node(schema_key, values, source=source)
    if check is not None:
        try:
            check(values)
        except ValueError as e:
            raise ConfigError(f"{source}: {schema_key}.{e}") from None
    return values
