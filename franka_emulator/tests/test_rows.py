"""The measured rows' tables: every line has the header's columns, and each row counts its trials, its
lifted trials and its other outcomes (the trial time stripped from an outcome, so equal outcomes group)."""

from franka_emulator.rows import physics_table, stack_table


def _cells(line):
    return [c.strip() for c in line.strip().strip("|").split("|")]


def _trials():
    lifted = {"lifted": True, "peak_force_n": 20.0, "trial_t_s": 9.0, "time_s": 8.0, "wall_s": 40.0}
    dropped = {"lifted": False, "peak_force_n": 30.0, "outcome": "slip at 7.25 s", "cause": "slip", "wall_s": 50.0,
               "reflexes": 1, "reflex": True}
    timed_out = {"lifted": False, "peak_force_n": 10.0, "outcome": "slip at 9.5 s", "cause": "slip", "wall_s": 60.0}
    return {"conveyor 5": {0: lifted, 1: dropped, 2: timed_out}, "task2 nominal": {0: lifted}}


def test_each_table_line_has_the_header_s_columns_and_counts_its_outcomes():
    for table in (stack_table, physics_table):
        lines = table(_trials())
        width = len(_cells(lines[0]))
        assert len(lines) == 2 + 2 and all(len(_cells(line)) == width for line in lines), table.__name__
        conveyor, tabletop = (_cells(line) for line in lines[2:])
        assert conveyor[:4] == ["conveyor 5 m/min", "3", "1/3", "1"], table.__name__
        assert conveyor[-1] == "slip (2)", table.__name__
        assert tabletop[0] == "tabletop (Table 1 task 2)" and tabletop[2] == "1/1" and tabletop[-1] == "-"
