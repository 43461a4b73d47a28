#!/usr/bin/env python3
"""count_instructions.py's parts on cases worked out by hand (test firmware_count_instructions):
the operation of a mnemonic, and the instructions and cycles of a tick from a short trace, each
cycle figure added up from the Cortex-M4 timings the script's docstring states."""
import pathlib
import sys
import unittest

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import count_instructions as ci  # noqa: E402


class Operation(unittest.TestCase):
    def test_condition_codes_widths_and_flags_are_stripped(self):
        cases = {"bne.n": "b", "bls.n": "b", "blt.w": "b", "bl": "bl", "bx": "bx", "bxeq": "bx", "blx": "blx",
                 "movs": "mov", "lsls": "lsl", "teq": "teq", "mls": "mls", "vmls.f32": "vmls", "moveq": "mov",
                 "popgt": "pop", "ldrbne.w": "ldrb", "orrsne.w": "orr", "bics": "bic", "vmovpl.f32": "vmov",
                 "vldreq": "vldr", "ite": "it", "vcvt.s32.f32": "vcvt", "vfma.f32": "vfma"}
        for mnemonic, operation in cases.items():
            self.assertEqual(ci.base(mnemonic), operation, mnemonic)


class Tick(unittest.TestCase):
    # A tick: the SysTick read (ldr at 0x100), the return (bx lr) to a loop at 0x200 that runs
    # twice (bne taken once, then not), a call back to the read. Seven instructions in the window.
    INSTRUCTIONS = {
        0x100: ("ldr", "r0, [r3, #24]", 2), 0x102: ("bx", "lr", 2),
        0x200: ("adds", "r0, #1", 2), 0x202: ("bne.n", "200 <loop>", 2), 0x204: ("bl", "100 <read>", 4),
        0x208: ("vdiv.f32", "s0, s1, s2", 4),
    }
    TRACE = [0x100, 0x102, 0x200, 0x202, 0x200, 0x202, 0x204, 0x100, 0x102, 0x208]

    def test_one_window_between_two_reads(self):
        ticks = ci.ticks_from_trace(self.INSTRUCTIONS, 0x100, self.TRACE)
        self.assertEqual(len(ticks), 1)
        count, lower, upper = ticks[0]
        self.assertEqual(count, 7)
        # lower: ldr 1, bx taken 1+1, adds 1, bne taken 1+1, adds 1, bne not taken 1, bl taken 1+1
        self.assertEqual(lower, 1 + 2 + 1 + 2 + 1 + 1 + 2)
        # upper: ldr 2+5 wait states, bx 1+3+5, adds 1, bne taken 1+3+5, adds 1, bne 1, bl 1+3+5
        self.assertEqual(upper, 7 + 9 + 1 + 9 + 1 + 1 + 9)

    def test_a_sequential_fetch_of_a_new_flash_line_pays_the_wait_states(self):
        # 128-bit (16-byte) lines, 5 wait states: 0x10e -> 0x110 enters line 0x11 (5); within a
        # line nothing; a 4-byte instruction at 0x11e crosses into line 0x12 (5), and the one after
        # it, at 0x122, is in the line already fetched (0); after a taken branch the refill pays
        # the target's first line, and only a second line it crosses into costs (5).
        self.assertEqual(ci.fetch_stall(0x10e, 2, 0x110, 2, False), 5)
        self.assertEqual(ci.fetch_stall(0x110, 2, 0x112, 2, False), 0)
        self.assertEqual(ci.fetch_stall(0x11c, 2, 0x11e, 4, False), 5)
        self.assertEqual(ci.fetch_stall(0x11e, 4, 0x122, 2, False), 0)
        self.assertEqual(ci.fetch_stall(0x200, 2, 0x140, 2, True), 0)
        self.assertEqual(ci.fetch_stall(0x200, 2, 0x14e, 4, True), 5)

    def test_a_straight_run_across_two_lines_in_a_tick(self):
        # read at 0x10c, then 2-byte adds at 0x10e, 0x110 (a new line: 5 more), 0x112, and a bl
        # back to the read: upper = ldr 2+5, adds 1, adds 1 + 5, adds 1, bl 1+3+5 = 24.
        instructions = {0x10c: ("ldr", "r0, [r3, #24]", 2), 0x10e: ("adds", "r0, #1", 2),
                        0x110: ("adds", "r0, #1", 2), 0x112: ("adds", "r0, #1", 2),
                        0x114: ("bl", "10c <read>", 4)}
        ticks = ci.ticks_from_trace(instructions, 0x10c, [0x10c, 0x10e, 0x110, 0x112, 0x114, 0x10c])
        self.assertEqual(ticks, [(5, 1 + 1 + 1 + 1 + 2, 7 + 1 + 6 + 1 + 9)])

    def test_register_lists_and_long_operations(self):
        self.assertEqual(ci.cycles("push", "{r4, r5, r6, lr}", False), (5, 5))
        self.assertEqual(ci.cycles("pop", "{r4, r5, r6, pc}", True), (1 + 4 + 1, 1 + 4 + 3 + 2 * 5))
        self.assertEqual(ci.cycles("vpush", "{s16-s19}", False), (5, 5))
        self.assertEqual(ci.cycles("vdiv.f32", "s0, s1, s2", False), (14, 14))
        self.assertEqual(ci.cycles("vfma.f32", "s0, s1, s2", False), (3, 3))
        self.assertEqual(ci.cycles("vmov", "r0, r1, d0", False), (2, 2))


if __name__ == "__main__":
    unittest.main()
