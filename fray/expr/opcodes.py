"""Numeric op codes of the tape, as module constants that numba freezes into kernels.

Plain ints read from `ops.TABLE`, one per row, named as the op in capitals
(`tests/expr/test_ops.py` checks that none is missing), then the tape-only ops.
"""

from .ops import OPCODES, TAPE_ONLY

CONST = OPCODES["const"]
VAR = OPCODES["var"]
ADD = OPCODES["add"]
SUB = OPCODES["sub"]
MUL = OPCODES["mul"]
DIV = OPCODES["div"]
NEG = OPCODES["neg"]
ABS = OPCODES["abs"]
SIGN = OPCODES["sign"]
SQRT = OPCODES["sqrt"]
EXP = OPCODES["exp"]
LOG = OPCODES["log"]
SIN = OPCODES["sin"]
COS = OPCODES["cos"]
TAN = OPCODES["tan"]
ATAN2 = OPCODES["atan2"]
POW = OPCODES["pow"]
POWI = OPCODES["powi"]
MIN = OPCODES["min"]
MAX = OPCODES["max"]
FLOOR = OPCODES["floor"]
LT = OPCODES["lt"]
LE = OPCODES["le"]
SELECT = OPCODES["select"]
NOISE = OPCODES["noise"]
NOISE_DX = OPCODES["noise_dx"]
NOISE_DY = OPCODES["noise_dy"]
NOISE_DZ = OPCODES["noise_dz"]
SINCOS = TAPE_ONLY["sincos"]
