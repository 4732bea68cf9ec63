"""Declaring a node's parameters from the schema, with descriptors, and validating them at start."""
from __future__ import annotations

from rcl_interfaces.msg import ParameterDescriptor

from .params import SCHEMA, ConfigError, load_config, validate_node


def declare_validated(node, schema_key: str, check=None) -> dict:
    """Declare every parameter of ``schema_key`` on ``node`` (defaults from config/defaults.yaml,
    overridable by --params-file / -p / parameter_overrides) and return the validated values.

    ``check``: the owning package's rule over these values (``params.load_config``'s ``checks``).
    Raises ConfigError naming the parameter and its allowed range.
    """
    defaults = load_config()[schema_key]
    for name, spec in SCHEMA[schema_key].items():
        desc = ParameterDescriptor(name=name, description=spec.description,
                                   additional_constraints=f"must be {spec.allowed()}",
                                   dynamic_typing=True)
        node.declare_parameter(name, defaults[name], desc)
    values = {}
    for name, spec in SCHEMA[schema_key].items():
        v = node.get_parameter(name).value
        if spec.kind.endswith("_array"):
            # an empty YAML list arrives as an unset parameter (None) or an empty byte array
            v = [] if v is None else list(v)
        values[name] = v
    source = f"node {node.get_fully_qualified_name()}"
    values = validate_node(schema_key, values, source=source)
    if check is not None:
        try:
            check(values)
        except ValueError as e:
            raise ConfigError(f"{source}: {schema_key}.{e}") from None
    return values
