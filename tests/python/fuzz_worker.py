"""One batch of random FMI call sequences against one FMU binary (ctypes, no fmpy).

    python fuzz_worker.py <fmi2|fmi3> <library.so> <token> <variables.json> <seed> <sequences> <trace-file>

Each sequence instantiates (sometimes with bad arguments), then makes random
calls: right and wrong states, known and unknown value references, NaN, Inf,
0, negative, huge and tiny values and step sizes, null pointers where the
standard allows them to be checked, a foreign instance pointer, FMU states
saved, restored, serialized, corrupted and deserialized; it ends by freeing
everything it owns. Every call must return a valid status, and some results
are known in advance (oracle): a non-finite Real, an unknown value reference,
a step size that is not finite and > 0, a null instance, a call on a Fatal
instance are never OK.

Before each call the worker appends it to the trace file (flushed), so the
parent can show the last calls if the process dies. On success it prints a
JSON summary (calls and statuses per function) and exits 0; an oracle
violation exits 1 with a message. A crash or a hang is the parent's to see.

Never done (undefined behaviour by the standards, not the FMU's to survive):
dangling pointers (freed instances or states), arrays shorter than the count
passed, a state of one FMU passed to another's library.
"""

import ctypes as C
import json
import math
import random
import sys

OK, WARNING, DISCARD, ERROR, FATAL = 0, 1, 2, 3, 4
VALID = {OK, WARNING, DISCARD, ERROR, FATAL}

REALS = [math.nan, -math.nan, math.inf, -math.inf, 0.0, -0.0, 1e308, -1e308, 5e-324, -5e-324, 1e-300,
         2.2250738585072014e-308, 1.0, -1.0, 1e-3, -1e-3, 1e6, 12345.678, 0.3, 0.9999, 1.0000001]
INTS = [0, 1, -1, 2, 3, 4, 5, -5, 7, 2**31 - 1, -2**31, 1001, 999]
U64S = [0, 1, 2, 42, 2**31, 2**32 + 5, 2**63, 2**64 - 1]
STEPS = [1e-4, 1e-4, 1e-4, 2.5e-5, 1e-3, 1e-2, 0.1, 1.0, 10.0, 1e3, 1e10, 1e100, 1e308, 1e-12, 1e-300,
         5e-324, 0.0, -0.0, -1e-4, math.nan, math.inf, -math.inf]
BAD_VRS = [99999, 2**32 - 1, 2**31, 17000, 299, 104, 199, 242, 54]


class Oracle(Exception):
    pass


def real_value(rng, scale=1e-3):
    r = rng.random()
    if r < 0.5:
        return rng.choice(REALS)
    if r < 0.8:
        return rng.gauss(0.0, scale)
    return rng.uniform(-1e3, 1e3)


class Target:
    """Common sequence logic; the subclasses map it onto FMI 2 / FMI 3."""

    def __init__(self, lib_path, token, variables, rng, trace):
        self.lib = C.CDLL(lib_path)
        self.token = token.encode()
        self.vars = variables  # name -> {vr, type, causality, variability, min, max}
        self.by_vr = {v["vr"]: v for v in variables.values()}
        self.rng = rng
        self.trace = trace
        self.summary = {}
        self.c = None  # instance pointer
        self.t = 0.0  # the FMU's time when all went well
        self.fatal = False
        self.states = []  # (pointer, time) owned by us
        self.blobs = []
        self.foreign = C.create_string_buffer(256)  # readable memory that is no instance

    # ---------------------------------------------------------- helpers

    def fn(self, name, restype, *argtypes):
        f = getattr(self.lib, name)
        f.restype = restype
        f.argtypes = list(argtypes)
        return f

    def call(self, name, f, *args, expect_not_ok=False, why=""):
        self.trace.write(f"{name}{tuple(a if isinstance(a, (int, float, str, bytes, type(None))) else type(a).__name__ for a in args)}\n")
        self.trace.flush()
        s = f(*args)
        if f.restype is None or f.restype is C.c_void_p:
            return s
        if s not in VALID:
            raise Oracle(f"{name} returned invalid status {s}")
        if expect_not_ok and s == OK:
            raise Oracle(f"{name} returned OK but should not ({why})")
        if self.fatal and s == OK and name not in self.always_ok:
            raise Oracle(f"{name} returned OK on a Fatal instance")
        if s == FATAL:
            self.fatal = True
        d = self.summary.setdefault(name, [0, 0, 0, 0, 0])
        d[s] += 1
        return s

    def vr_list(self, types, settable=None):
        """Random value references: mostly of the given types, sometimes unknown ones."""
        rng = self.rng
        n = rng.choice([0, 1, 1, 2, 3, 4, 6])
        pool = [v for v in self.vars.values() if v["type"] in types and (settable is None or settable(v))]
        vrs, bad = [], False
        for _ in range(n):
            if rng.random() < 0.12 or not pool:
                vrs.append(rng.choice(BAD_VRS))
                bad = bad or vrs[-1] not in self.by_vr or self.by_vr[vrs[-1]]["type"] not in types
            else:
                vrs.append(rng.choice(pool)["vr"])
        return vrs, bad

    def values_for(self, vrs, kind):
        out = []
        for vr in vrs:
            v = self.by_vr.get(vr)
            r = self.rng.random()
            if kind == "real":
                if v and r < 0.5 and v.get("start") is not None:
                    out.append(float(v["start"]) * self.rng.choice([1.0, 1.0, 0.5, 2.0, -1.0, 1.0000001]))
                else:
                    out.append(real_value(self.rng))
            elif kind == "int":
                if v and r < 0.6 and v.get("min") is not None:
                    lo = int(v["min"])
                    hi = int(v["max"]) if v.get("max") is not None else lo + 8
                    out.append(self.rng.randint(lo, min(hi, lo + 8)))
                else:
                    out.append(self.rng.choice(INTS))
            elif kind == "u64":
                out.append(self.rng.choice(U64S))
            else:
                out.append(self.rng.choice([0, 1, 2, -1]))
        return out

    @staticmethod
    def arr(ctype, values):
        if not values:
            return None if random.random() < 0.5 else (ctype * 1)()
        return (ctype * len(values))(*values)

    def forbidden_int(self, vrs, values):
        """Element counts are kept small: a mesh of ~1000 elements per segment
        (the declared max) needs gigabytes (see the report); not fuzzed."""
        for vr, x in zip(vrs, values):
            v = self.by_vr.get(vr)
            if v and v["name"].startswith("shaft_elements") and x > 8:
                return True
        return False

    def step_size(self):
        return self.rng.choice(STEPS) if self.rng.random() < 0.6 else abs(self.rng.gauss(1e-4, 1e-4))

    def comm_point(self):
        r = self.rng.random()
        if r < 0.8:
            return self.t
        return self.rng.choice([self.t + 1.0, self.t - 1e-4, math.nan, math.inf, -1.0, 0.0, self.t * (1 + 1e-12)])

    # ---------------------------------------------------------- a sequence

    def sequence(self, n_calls):
        self.fatal = False
        self.t = 0.0
        self.instantiate()
        if self.c is None:
            return
        # Mostly walk towards stepping, with random calls in between.
        ops = self.ops()
        weights = [w for _, w in ops]
        for _ in range(n_calls):
            op = self.rng.choices(ops, weights)[0][0]
            op()
        self.cleanup()

    def cleanup(self):
        for st, _ in self.states:
            self.free_state(st)
        self.states.clear()
        self.free_instance()

    def run(self, n_sequences):
        for _ in range(n_sequences):
            self.sequence(self.rng.randint(1, 60))
            if self.rng.random() < 0.1:
                self.null_and_foreign()
        return self.summary


class Fmi2(Target):
    always_ok = {"fmi2FreeFMUstate"}

    def __init__(self, *a):
        super().__init__(*a)
        P, U, D, I, S = C.c_void_p, C.c_uint, C.c_double, C.c_int, C.c_size_t
        self.Logger = C.CFUNCTYPE(None, P, C.c_char_p, I, C.c_char_p, C.c_char_p)

        class Callbacks(C.Structure):
            _fields_ = [("logger", self.Logger), ("allocateMemory", P), ("freeMemory", P),
                        ("stepFinished", P), ("componentEnvironment", P)]

        self.Callbacks = Callbacks
        self.log_fn = self.Logger(lambda env, inst, status, cat, msg: None)
        f = self.fn
        self.instantiate_fn = f("fmi2Instantiate", P, C.c_char_p, I, C.c_char_p, C.c_char_p, C.POINTER(Callbacks), I, I)
        self.free_fn = f("fmi2FreeInstance", None, P)
        self.setup = f("fmi2SetupExperiment", I, P, I, D, D, I, D)
        self.enter = f("fmi2EnterInitializationMode", I, P)
        self.exit = f("fmi2ExitInitializationMode", I, P)
        self.terminate = f("fmi2Terminate", I, P)
        self.reset = f("fmi2Reset", I, P)
        self.debug = f("fmi2SetDebugLogging", I, P, I, S, C.POINTER(C.c_char_p))
        self.get_real = f("fmi2GetReal", I, P, C.POINTER(U), S, C.POINTER(D))
        self.set_real = f("fmi2SetReal", I, P, C.POINTER(U), S, C.POINTER(D))
        self.get_int = f("fmi2GetInteger", I, P, C.POINTER(U), S, C.POINTER(I))
        self.set_int = f("fmi2SetInteger", I, P, C.POINTER(U), S, C.POINTER(I))
        self.get_bool = f("fmi2GetBoolean", I, P, C.POINTER(U), S, C.POINTER(I))
        self.set_bool = f("fmi2SetBoolean", I, P, C.POINTER(U), S, C.POINTER(I))
        self.get_str = f("fmi2GetString", I, P, C.POINTER(U), S, C.POINTER(C.c_char_p))
        self.set_str = f("fmi2SetString", I, P, C.POINTER(U), S, C.POINTER(C.c_char_p))
        self.do_step = f("fmi2DoStep", I, P, D, D, I)
        self.cancel = f("fmi2CancelStep", I, P)
        self.get_status = f("fmi2GetStatus", I, P, I, C.POINTER(I))
        self.get_real_status = f("fmi2GetRealStatus", I, P, I, C.POINTER(D))
        self.get_state_fn = f("fmi2GetFMUstate", I, P, C.POINTER(P))
        self.set_state_fn = f("fmi2SetFMUstate", I, P, P)
        self.free_state_fn = f("fmi2FreeFMUstate", I, P, C.POINTER(P))
        self.state_size = f("fmi2SerializedFMUstateSize", I, P, P, C.POINTER(S))
        self.serialize_fn = f("fmi2SerializeFMUstate", I, P, P, C.c_char_p, S)
        self.deserialize_fn = f("fmi2DeSerializeFMUstate", I, P, C.c_char_p, S, C.POINTER(P))
        self.dir_der = f("fmi2GetDirectionalDerivative", I, P, C.POINTER(U), S, C.POINTER(U), S, C.POINTER(D), C.POINTER(D))
        self.set_time = f("fmi2SetTime", I, P, D)
        self.event_mode = f("fmi2EnterEventMode", I, P)

    def instantiate(self):
        rng = self.rng
        cb = self.Callbacks(self.log_fn if rng.random() < 0.8 else self.Logger(), None, None, None, None)
        name, typ, token, cbp = b"fuzz", 1, self.token, C.byref(cb)
        bad = False
        r = rng.random()
        if r < 0.05:
            name, bad = rng.choice([b"", None]), True
        elif r < 0.10:
            typ, bad = rng.choice([0, 2, -1]), True
        elif r < 0.15:
            token, bad = rng.choice([b"{00000000-0000-0000-0000-000000000000}", b"", None, self.token[:-1]]), True
        elif r < 0.18:
            cbp, bad = None, True
        elif r < 0.22:
            name = rng.choice([b"%s%s%n%x", b"\xff\xfe", b"x" * 5000])
        maybe = name == b"\xff\xfe"  # not UTF-8: may be refused
        self.trace.write(f"fmi2Instantiate(name={name!r:.40}, type={typ}, token_ok={token == self.token})\n")
        self.trace.flush()
        self.c = self.instantiate_fn(name, typ, token, b"file:///tmp/", cbp, 0, rng.random() < 0.5)
        self.cb = cb
        if bad and self.c:
            raise Oracle("fmi2Instantiate accepted bad arguments")
        if not bad and not maybe and not self.c:
            raise Oracle("fmi2Instantiate refused good arguments")

    def time_now(self):
        """The FMU's time (the independent variable, vr 0); NaN if it cannot be read."""
        vr, out = (C.c_uint * 1)(0), (C.c_double * 1)()
        return out[0] if self.call("fmi2GetReal", self.get_real, self.c, vr, 1, out) == OK else math.nan

    def free_instance(self):
        if self.c:
            self.trace.write("fmi2FreeInstance\n")
            self.trace.flush()
            self.free_fn(self.c)
            self.c = None

    def free_state(self, st):
        p = C.c_void_p(st)
        self.call("fmi2FreeFMUstate", self.free_state_fn, self.c, C.byref(p))

    def null_and_foreign(self):
        for inst in (None, C.cast(self.foreign, C.c_void_p)):
            self.call("fmi2DoStep", self.do_step, inst, 0.0, 1e-4, 1, expect_not_ok=True, why="no instance")
            self.call("fmi2GetReal", self.get_real, inst, None, 0, None, expect_not_ok=True, why="no instance")
            self.call("fmi2Terminate", self.terminate, inst, expect_not_ok=True, why="no instance")
        self.free_fn(None)
        self.free_fn(C.cast(self.foreign, C.c_void_p))

    def ops(self):
        rng, c = self.rng, lambda: self.c

        def setup():
            t0 = rng.choice([0.0, 0.0, 0.0, 1.5, -2.0, math.nan, 1e300])
            s = self.call("fmi2SetupExperiment", self.setup, c(), rng.random() < 0.5, real_value(rng), t0,
                          rng.random() < 0.3, rng.choice([1.0, 0.0, -1.0, math.nan, 1e9]))
            if s == OK:
                self.t = t0

        def enter():
            self.call("fmi2EnterInitializationMode", self.enter, c())

        def exit_():
            self.call("fmi2ExitInitializationMode", self.exit, c())

        def init():
            setup()
            enter()
            set_real()
            set_int()
            exit_()

        def step():
            t, h = self.comm_point(), self.step_size()
            bad = not (math.isfinite(h) and h > 0) or not math.isfinite(t)
            s = self.call("fmi2DoStep", self.do_step, c(), t, h, rng.random() < 0.5, expect_not_ok=bad, why=f"t={t}, h={h}")
            if s == OK:
                self.t = t + h

        def steps():
            for _ in range(rng.randint(1, 20)):
                s = self.call("fmi2DoStep", self.do_step, c(), self.t, 1e-4, 1)
                if s == OK:
                    self.t += 1e-4
                set_inputs()

        def set_inputs():
            vrs = [v["vr"] for v in self.vars.values() if v["causality"] == "input"]
            vals = [real_value(rng) if rng.random() < 0.1 else rng.gauss(0, 1e-4) for _ in vrs]
            bad = any(not math.isfinite(x) for x in vals)
            self.call("fmi2SetReal", self.set_real, c(), self.arr(C.c_uint, vrs), len(vrs), self.arr(C.c_double, vals),
                      expect_not_ok=bad, why="non-finite input")

        def set_real():
            vrs, bad = self.vr_list({"Real"})
            vals = self.values_for(vrs, "real")
            bad = bad or any(not math.isfinite(x) for x in vals)
            self.call("fmi2SetReal", self.set_real, c(), self.arr(C.c_uint, vrs), len(vrs), self.arr(C.c_double, vals),
                      expect_not_ok=bad, why="unknown vr or non-finite")

        def get_real():
            vrs, bad = self.vr_list({"Real"})
            out = (C.c_double * max(1, len(vrs)))()
            self.call("fmi2GetReal", self.get_real, c(), self.arr(C.c_uint, vrs), len(vrs), out,
                      expect_not_ok=bad, why="unknown vr")

        def set_int():
            vrs, bad = self.vr_list({"Integer"})
            vals = self.values_for(vrs, "int")
            if self.forbidden_int(vrs, vals):
                return
            self.call("fmi2SetInteger", self.set_int, c(), self.arr(C.c_uint, vrs), len(vrs), self.arr(C.c_int, vals),
                      expect_not_ok=bad, why="unknown vr")

        def get_int():
            vrs, bad = self.vr_list({"Integer"})
            out = (C.c_int * max(1, len(vrs)))()
            self.call("fmi2GetInteger", self.get_int, c(), self.arr(C.c_uint, vrs), len(vrs), out,
                      expect_not_ok=bad, why="unknown vr")

        def bool_and_string():
            vrs = [rng.choice(BAD_VRS + [v["vr"] for v in self.vars.values()]) for _ in range(rng.randint(1, 3))]
            ints = (C.c_int * len(vrs))(*[rng.choice([0, 1, 7]) for _ in vrs])
            strs = (C.c_char_p * len(vrs))(*[b"x" for _ in vrs])
            for name, f, buf in (("fmi2GetBoolean", self.get_bool, ints), ("fmi2SetBoolean", self.set_bool, ints),
                                 ("fmi2GetString", self.get_str, strs), ("fmi2SetString", self.set_str, strs)):
                self.call(name, f, c(), self.arr(C.c_uint, vrs), len(vrs), buf, expect_not_ok=True, why="no such variables")

        def null_arrays():
            n = rng.randint(1, 3)
            self.call("fmi2GetReal", self.get_real, c(), None, n, (C.c_double * n)(), expect_not_ok=True, why="null vr")
            self.call("fmi2SetReal", self.set_real, c(), (C.c_uint * n)(*([100] * n)), n, None, expect_not_ok=True, why="null value")

        def get_state():
            p = C.c_void_p(rng.choice([None] + [s for s, _ in self.states]) if rng.random() < 0.3 else None)
            reuse = p.value is not None
            s = self.call("fmi2GetFMUstate", self.get_state_fn, c(), C.byref(p))
            if s == OK and not reuse:
                self.states.append((p.value, self.t))
            elif s == OK and reuse:
                self.states = [(q, self.t if q == p.value else tq) for q, tq in self.states]

        def set_state():
            if not self.states or rng.random() < 0.1:
                self.call("fmi2SetFMUstate", self.set_state_fn, c(), rng.choice([None, C.cast(self.foreign, C.c_void_p)]),
                          expect_not_ok=True, why="no state")
                return
            st, _ = rng.choice(self.states)
            if self.call("fmi2SetFMUstate", self.set_state_fn, c(), st) == OK:
                self.t = self.time_now()

        def free_state():
            if self.states:
                st, _ = self.states.pop(rng.randrange(len(self.states)))
                self.free_state(st)
            else:
                p = C.c_void_p(None)
                self.call("fmi2FreeFMUstate", self.free_state_fn, c(), C.byref(p))

        def serialize():
            if not self.states:
                return
            st, t = rng.choice(self.states)
            n = C.c_size_t(0)
            if self.call("fmi2SerializedFMUstateSize", self.state_size, c(), st, C.byref(n)) != OK:
                return
            size = n.value if rng.random() < 0.8 else rng.choice([0, 1, max(0, n.value - 1)])
            buf = C.create_string_buffer(max(size, 1))
            s = self.call("fmi2SerializeFMUstate", self.serialize_fn, c(), st, buf, size,
                          expect_not_ok=size < n.value, why="buffer too small")
            if s == OK:
                self.blobs.append((buf.raw[:size], t))
                del self.blobs[:-4]

        def deserialize():
            blob, t = (rng.choice(self.blobs) if self.blobs else (b"", 0.0))
            blob = bytearray(blob)
            mutated = False
            r = rng.random()
            if blob and r < 0.4:  # corrupt it
                for _ in range(rng.randint(1, 4)):
                    i = rng.randrange(len(blob))
                    blob[i] ^= 1 << rng.randrange(8)
                mutated = True
            elif r < 0.5:
                blob = blob[: rng.randrange(len(blob) + 1)]
                mutated = True
            elif r < 0.6:
                blob = bytearray(rng.randbytes(rng.choice([0, 8, 36, 100, 1000])))
                mutated = True
            p = C.c_void_p(None)
            s = self.call("fmi2DeSerializeFMUstate", self.deserialize_fn, c(), bytes(blob), len(blob), C.byref(p))
            if s == OK:
                self.states.append((p.value, t if not mutated else math.nan))

        def misc():
            k = rng.randrange(9)
            if k == 0:
                self.call("fmi2CancelStep", self.cancel, c())
            elif k == 1:
                v = C.c_int(0)
                self.call("fmi2GetStatus", self.get_status, c(), rng.randint(-1, 4), C.byref(v))
            elif k == 2:
                v = C.c_double(0)
                self.call("fmi2GetRealStatus", self.get_real_status, c(), rng.randint(-1, 4), C.byref(v))
            elif k == 3:
                cats = (C.c_char_p * 2)(b"logAll", rng.choice([b"logEvents", b"nonsense", b"logStatusError"]))
                self.call("fmi2SetDebugLogging", self.debug, c(), rng.random() < 0.5, rng.randint(0, 2), cats)
            elif k == 4:
                self.call("fmi2GetDirectionalDerivative", self.dir_der, c(), None, 0, None, 0, None, None,
                          expect_not_ok=True, why="not provided")
            elif k == 5:
                self.call("fmi2SetTime", self.set_time, c(), 1.0, expect_not_ok=True, why="Model Exchange only")
            elif k == 6:
                self.call("fmi2EnterEventMode", self.event_mode, c(), expect_not_ok=True, why="Model Exchange only")
            elif k == 7:
                self.call("fmi2Terminate", self.terminate, c())
            else:
                if self.call("fmi2Reset", self.reset, c()) == OK:
                    self.t = 0.0
                    self.fatal = False

        return [(init, 8), (setup, 1), (enter, 2), (exit_, 2), (step, 10), (steps, 6), (set_inputs, 4),
                (set_real, 6), (get_real, 5), (set_int, 3), (get_int, 2), (bool_and_string, 1), (null_arrays, 1),
                (get_state, 3), (set_state, 3), (free_state, 2), (serialize, 3), (deserialize, 3), (misc, 4)]


class Fmi3(Target):
    always_ok = {"fmi3FreeFMUState"}

    def __init__(self, *a):
        super().__init__(*a)
        P, U, D, I, S, B = C.c_void_p, C.c_uint, C.c_double, C.c_int, C.c_size_t, C.c_bool
        self.Log = C.CFUNCTYPE(None, P, I, C.c_char_p, C.c_char_p)
        self.log_fn = self.Log(lambda env, status, cat, msg: None)
        f = self.fn
        self.instantiate_fn = f("fmi3InstantiateCoSimulation", P, C.c_char_p, C.c_char_p, C.c_char_p, B, B, B, B,
                                C.POINTER(U), S, P, self.Log, P)
        self.instantiate_me = f("fmi3InstantiateModelExchange", P, C.c_char_p, C.c_char_p, C.c_char_p, B, B, P, self.Log)
        self.free_fn = f("fmi3FreeInstance", None, P)
        self.enter = f("fmi3EnterInitializationMode", I, P, B, D, D, B, D)
        self.exit = f("fmi3ExitInitializationMode", I, P)
        self.terminate = f("fmi3Terminate", I, P)
        self.reset = f("fmi3Reset", I, P)
        self.debug = f("fmi3SetDebugLogging", I, P, B, S, C.POINTER(C.c_char_p))
        self.get_f64 = f("fmi3GetFloat64", I, P, C.POINTER(U), S, C.POINTER(D), S)
        self.set_f64 = f("fmi3SetFloat64", I, P, C.POINTER(U), S, C.POINTER(D), S)
        self.get_f32 = f("fmi3GetFloat32", I, P, C.POINTER(U), S, C.POINTER(C.c_float), S)
        self.get_i32 = f("fmi3GetInt32", I, P, C.POINTER(U), S, C.POINTER(C.c_int32), S)
        self.set_i32 = f("fmi3SetInt32", I, P, C.POINTER(U), S, C.POINTER(C.c_int32), S)
        self.get_u64 = f("fmi3GetUInt64", I, P, C.POINTER(U), S, C.POINTER(C.c_uint64), S)
        self.set_u64 = f("fmi3SetUInt64", I, P, C.POINTER(U), S, C.POINTER(C.c_uint64), S)
        self.get_bool = f("fmi3GetBoolean", I, P, C.POINTER(U), S, C.POINTER(B), S)
        self.set_bool = f("fmi3SetBoolean", I, P, C.POINTER(U), S, C.POINTER(B), S)
        self.get_str = f("fmi3GetString", I, P, C.POINTER(U), S, C.POINTER(C.c_char_p), S)
        self.do_step = f("fmi3DoStep", I, P, D, D, B, C.POINTER(B), C.POINTER(B), C.POINTER(B), C.POINTER(D))
        self.step_mode = f("fmi3EnterStepMode", I, P)
        self.event_mode = f("fmi3EnterEventMode", I, P)
        self.config_mode = f("fmi3EnterConfigurationMode", I, P)
        self.get_state_fn = f("fmi3GetFMUState", I, P, C.POINTER(P))
        self.set_state_fn = f("fmi3SetFMUState", I, P, P)
        self.free_state_fn = f("fmi3FreeFMUState", I, P, C.POINTER(P))
        self.state_size = f("fmi3SerializedFMUStateSize", I, P, P, C.POINTER(S))
        self.serialize_fn = f("fmi3SerializeFMUState", I, P, P, C.c_char_p, S)
        self.deserialize_fn = f("fmi3DeserializeFMUState", I, P, C.c_char_p, S, C.POINTER(P))
        self.n_deps = f("fmi3GetNumberOfVariableDependencies", I, P, U, C.POINTER(S))
        self.out_der = f("fmi3GetOutputDerivatives", I, P, C.POINTER(U), S, C.POINTER(I), C.POINTER(D), S)

    def instantiate(self):
        rng = self.rng
        name, token, bad = b"fuzz", self.token, False
        r = rng.random()
        if r < 0.05:
            name, bad = rng.choice([b"", None]), True
        elif r < 0.12:
            token, bad = rng.choice([b"{00000000-0000-0000-0000-000000000000}", b"", None, self.token[1:]]), True
        elif r < 0.16:
            name = rng.choice([b"%s%s%n%x", b"\xff\xfe", b"x" * 5000])
        maybe = name == b"\xff\xfe"  # not UTF-8: may be refused
        log = self.log_fn if rng.random() < 0.8 else self.Log()
        if rng.random() < 0.04:
            self.trace.write("fmi3InstantiateModelExchange\n")
            self.trace.flush()
            p = self.instantiate_me(b"me", self.token, None, False, False, None, log)
            if p:
                raise Oracle("fmi3InstantiateModelExchange succeeded on a Co-Simulation-only FMU")
        self.trace.write(f"fmi3InstantiateCoSimulation(name={name!r:.40}, token_ok={token == self.token})\n")
        self.trace.flush()
        req = (C.c_uint * 2)(200, 201)
        event_mode, n_req = rng.random() < 0.1, 2 if rng.random() < 0.05 else 0
        self.c = self.instantiate_fn(name, token, b"/tmp/", False, rng.random() < 0.5, event_mode,
                                     rng.random() < 0.2, req if n_req else None, n_req, None, log, None)
        if bad and self.c:
            raise Oracle("fmi3InstantiateCoSimulation accepted bad arguments")
        if not bad and not maybe and not self.c and not (event_mode or n_req):
            raise Oracle("fmi3InstantiateCoSimulation refused good arguments")

    def time_now(self):
        vr, out = (C.c_uint * 1)(0), (C.c_double * 1)()
        return out[0] if self.call("fmi3GetFloat64", self.get_f64, self.c, vr, 1, out, 1) == OK else math.nan

    def free_instance(self):
        if self.c:
            self.trace.write("fmi3FreeInstance\n")
            self.trace.flush()
            self.free_fn(self.c)
            self.c = None

    def free_state(self, st):
        p = C.c_void_p(st)
        self.call("fmi3FreeFMUState", self.free_state_fn, self.c, C.byref(p))

    def null_and_foreign(self):
        flags = [C.c_bool() for _ in range(3)]
        last = C.c_double()
        for inst in (None, C.cast(self.foreign, C.c_void_p)):
            self.call("fmi3DoStep", self.do_step, inst, 0.0, 1e-4, True, *map(C.byref, flags), C.byref(last),
                      expect_not_ok=True, why="no instance")
            self.call("fmi3Terminate", self.terminate, inst, expect_not_ok=True, why="no instance")
        self.free_fn(None)
        self.free_fn(C.cast(self.foreign, C.c_void_p))

    def ops(self):
        rng, c = self.rng, lambda: self.c

        def enter():
            t0 = rng.choice([0.0, 0.0, 0.0, 1.5, -2.0, math.nan, 1e300])
            s = self.call("fmi3EnterInitializationMode", self.enter, c(), rng.random() < 0.5, real_value(rng), t0,
                          rng.random() < 0.3, rng.choice([1.0, 0.0, -1.0, math.nan]))
            if s == OK:
                self.t = t0

        def exit_():
            self.call("fmi3ExitInitializationMode", self.exit, c())

        def init():
            enter()
            set_f64()
            set_int()
            exit_()

        def do_step(t, h, bad=False):
            flags = [C.c_bool() for _ in range(3)]
            last = C.c_double()
            use_null = rng.random() < 0.03
            ptrs = [None] * 4 if use_null else [*map(C.byref, flags), C.byref(last)]
            s = self.call("fmi3DoStep", self.do_step, c(), t, h, rng.random() < 0.5, *ptrs,
                          expect_not_ok=bad or use_null, why=f"t={t}, h={h}, null out pointers={use_null}")
            if s == OK:
                self.t = t + h
            return s

        def step():
            t, h = self.comm_point(), self.step_size()
            do_step(t, h, not (math.isfinite(h) and h > 0) or not math.isfinite(t))

        def steps():
            for _ in range(rng.randint(1, 20)):
                do_step(self.t, 1e-4)
                set_inputs()

        def set_inputs():
            vrs = [v["vr"] for v in self.vars.values() if v["causality"] == "input"]
            vals = [real_value(rng) if rng.random() < 0.1 else rng.gauss(0, 1e-4) for _ in vrs]
            bad = any(not math.isfinite(x) for x in vals)
            self.call("fmi3SetFloat64", self.set_f64, c(), self.arr(C.c_uint, vrs), len(vrs), self.arr(C.c_double, vals),
                      len(vrs), expect_not_ok=bad, why="non-finite input")

        def set_f64():
            vrs, bad = self.vr_list({"Float64"})
            vals = self.values_for(vrs, "real")
            bad = bad or any(not math.isfinite(x) for x in vals)
            nv = len(vals) if rng.random() < 0.9 else len(vals) + 1
            buf = (C.c_double * max(1, nv))(*(vals + [0.0] * (nv - len(vals))))
            self.call("fmi3SetFloat64", self.set_f64, c(), self.arr(C.c_uint, vrs), len(vrs), buf, nv,
                      expect_not_ok=bad or nv != len(vrs), why="unknown vr, non-finite or nValues wrong")

        def get_f64():
            vrs, bad = self.vr_list({"Float64"})
            nv = len(vrs) if rng.random() < 0.9 else max(0, len(vrs) - 1)
            out = (C.c_double * max(1, len(vrs)))()
            self.call("fmi3GetFloat64", self.get_f64, c(), self.arr(C.c_uint, vrs), len(vrs), out, nv,
                      expect_not_ok=bad or nv != len(vrs), why="unknown vr or nValues wrong")

        def set_int():
            vrs, bad = self.vr_list({"Int32"})
            vals = self.values_for(vrs, "int")
            if not self.forbidden_int(vrs, vals):
                self.call("fmi3SetInt32", self.set_i32, c(), self.arr(C.c_uint, vrs), len(vrs), self.arr(C.c_int32, vals),
                          len(vrs), expect_not_ok=bad, why="unknown vr")
            vrs, bad = self.vr_list({"UInt64"})
            vals = self.values_for(vrs, "u64")
            self.call("fmi3SetUInt64", self.set_u64, c(), self.arr(C.c_uint, vrs), len(vrs), self.arr(C.c_uint64, vals),
                      len(vrs), expect_not_ok=bad, why="unknown vr")

        def get_int():
            vrs, bad = self.vr_list({"Int32"})
            out = (C.c_int32 * max(1, len(vrs)))()
            self.call("fmi3GetInt32", self.get_i32, c(), self.arr(C.c_uint, vrs), len(vrs), out, len(vrs),
                      expect_not_ok=bad, why="unknown vr")
            vrs, bad = self.vr_list({"UInt64"})
            out = (C.c_uint64 * max(1, len(vrs)))()
            self.call("fmi3GetUInt64", self.get_u64, c(), self.arr(C.c_uint, vrs), len(vrs), out, len(vrs),
                      expect_not_ok=bad, why="unknown vr")

        def wrong_types():
            vrs = [rng.choice(BAD_VRS + [v["vr"] for v in self.vars.values()]) for _ in range(rng.randint(1, 3))]
            n = len(vrs)
            self.call("fmi3GetFloat32", self.get_f32, c(), self.arr(C.c_uint, vrs), n, (C.c_float * n)(), n,
                      expect_not_ok=True, why="no Float32")
            self.call("fmi3GetBoolean", self.get_bool, c(), self.arr(C.c_uint, vrs), n, (C.c_bool * n)(), n,
                      expect_not_ok=True, why="no Boolean")
            self.call("fmi3SetBoolean", self.set_bool, c(), self.arr(C.c_uint, vrs), n, (C.c_bool * n)(), n,
                      expect_not_ok=True, why="no Boolean")
            self.call("fmi3GetString", self.get_str, c(), self.arr(C.c_uint, vrs), n, (C.c_char_p * n)(), n,
                      expect_not_ok=True, why="no String")

        def null_arrays():
            n = rng.randint(1, 3)
            self.call("fmi3GetFloat64", self.get_f64, c(), None, n, (C.c_double * n)(), n, expect_not_ok=True, why="null vr")
            self.call("fmi3SetFloat64", self.set_f64, c(), (C.c_uint * n)(*([100] * n)), n, None, n,
                      expect_not_ok=True, why="null values")

        def get_state():
            p = C.c_void_p(None)
            if self.call("fmi3GetFMUState", self.get_state_fn, c(), C.byref(p)) == OK:
                self.states.append((p.value, self.t))

        def set_state():
            if not self.states or rng.random() < 0.1:
                self.call("fmi3SetFMUState", self.set_state_fn, c(), rng.choice([None, C.cast(self.foreign, C.c_void_p)]),
                          expect_not_ok=True, why="no state")
                return
            st, _ = rng.choice(self.states)
            if self.call("fmi3SetFMUState", self.set_state_fn, c(), st) == OK:
                self.t = self.time_now()

        def free_state():
            if self.states:
                st, _ = self.states.pop(rng.randrange(len(self.states)))
                self.free_state(st)

        def serialize():
            if not self.states:
                return
            st, t = rng.choice(self.states)
            n = C.c_size_t(0)
            if self.call("fmi3SerializedFMUStateSize", self.state_size, c(), st, C.byref(n)) != OK:
                return
            size = n.value if rng.random() < 0.8 else rng.choice([0, 1, max(0, n.value - 1)])
            buf = C.create_string_buffer(max(size, 1))
            s = self.call("fmi3SerializeFMUState", self.serialize_fn, c(), st, buf, size,
                          expect_not_ok=size < n.value, why="buffer too small")
            if s == OK:
                self.blobs.append((buf.raw[:size], t))
                del self.blobs[:-4]

        def deserialize():
            blob, t = (rng.choice(self.blobs) if self.blobs else (b"", 0.0))
            blob = bytearray(blob)
            mutated = False
            r = rng.random()
            if blob and r < 0.4:
                for _ in range(rng.randint(1, 4)):
                    i = rng.randrange(len(blob))
                    blob[i] ^= 1 << rng.randrange(8)
                mutated = True
            elif r < 0.5:
                blob = blob[: rng.randrange(len(blob) + 1)]
                mutated = True
            elif r < 0.6:
                blob = bytearray(rng.randbytes(rng.choice([0, 8, 36, 100, 1000])))
                mutated = True
            p = C.c_void_p(None)
            if self.call("fmi3DeserializeFMUState", self.deserialize_fn, c(), bytes(blob), len(blob), C.byref(p)) == OK:
                self.states.append((p.value, t if not mutated else math.nan))

        def misc():
            k = rng.randrange(8)
            if k == 0:
                self.call("fmi3EnterStepMode", self.step_mode, c())
            elif k == 1:
                self.call("fmi3EnterEventMode", self.event_mode, c())
            elif k == 2:
                self.call("fmi3EnterConfigurationMode", self.config_mode, c())
            elif k == 3:
                cats = (C.c_char_p * 2)(b"logAll", rng.choice([b"logEvents", b"nonsense", b"logStatusError"]))
                self.call("fmi3SetDebugLogging", self.debug, c(), rng.random() < 0.5, rng.randint(0, 2), cats)
            elif k == 4:
                n = C.c_size_t(0)
                self.call("fmi3GetNumberOfVariableDependencies", self.n_deps, c(),
                          rng.choice([200, 220, 99999, 0]), C.byref(n))
            elif k == 5:
                vr, order, out = (C.c_uint * 1)(220), (C.c_int * 1)(1), (C.c_double * 1)()
                self.call("fmi3GetOutputDerivatives", self.out_der, c(), vr, 1, order, out, 1)
            elif k == 6:
                self.call("fmi3Terminate", self.terminate, c())
            else:
                if self.call("fmi3Reset", self.reset, c()) == OK:
                    self.t = 0.0
                    self.fatal = False

        return [(init, 8), (enter, 2), (exit_, 2), (step, 10), (steps, 6), (set_inputs, 4), (set_f64, 6),
                (get_f64, 5), (set_int, 3), (get_int, 2), (wrong_types, 1), (null_arrays, 1), (get_state, 3),
                (set_state, 3), (free_state, 2), (serialize, 3), (deserialize, 3), (misc, 4)]


def main():
    version, lib, token, var_file, seed, n_seq, trace_path = sys.argv[1:8]
    with open(var_file) as f:
        variables = json.load(f)
    rng = random.Random(int(seed))
    random.seed(int(seed))
    with open(trace_path, "w") as trace:
        cls = Fmi2 if version == "fmi2" else Fmi3
        target = cls(lib, token, variables, rng, trace)
        try:
            summary = target.run(int(n_seq))
        except Oracle as e:
            print(f"ORACLE: {e}", flush=True)
            sys.exit(1)
    print(json.dumps(summary))


if __name__ == "__main__":
    main()
