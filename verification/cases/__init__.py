"""The verification cases, by name (each module declares one ``CASE``)."""
from . import (channel_flow, gradient_reproduction, hydrostatic_column, kernel_unity,
               potential_flow_cylinder, taylor_green)

CASES = {c.name: c for c in (kernel_unity.CASE, gradient_reproduction.CASE, hydrostatic_column.CASE,
                             channel_flow.POISEUILLE, channel_flow.COUETTE,
                             potential_flow_cylinder.CASE, taylor_green.CASE)}
