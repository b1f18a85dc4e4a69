"""Session 29, issue 22: check 0 of decision_rule.txt. Seed 6 rerun with the same-arithmetic
speed changes against session 28's seed 6: every set's restart success and l_bar min / median /
max must be equal (the columns that depend on the candidates, not on the clock), object by object.
Also prints both runs' times per feasible candidate. usage: python3 check_identity.py"""
import os

HERE = os.path.dirname(os.path.abspath(__file__))


def rows(path):
    out = {}
    for line in open(path):
        cells = [c.strip() for c in line.strip().strip('|').split('|')]
        if len(cells) == 8 and cells[0] in ('leap', 'allegro') and cells[3].endswith('ms'):
            out[(cells[0], cells[1], cells[2])] = cells
    return out


before = rows(os.path.join(HERE, '..', '..', 'session28', 'synthesis', 'seed6.txt'))
after = rows(os.path.join(HERE, 'seed6_rerun.txt'))
assert before.keys() == after.keys(), 'the two runs have different sets or objects'
differ = 0
for key in before:
    b, a = before[key], after[key]
    same = b[4] == a[4] and b[7] == a[7]  # restart success; l_bar min / median / max
    differ += not same
    print(f'{"same " if same else "DIFF "} {key[0]:7} {key[1]:46} {key[2]:24} '
          f'{b[3]:>9} -> {a[3]:>9}   success {b[4]} / {a[4]}   l_bar {b[7]} / {a[7]}')
print(f'{len(before) - differ} of {len(before)} rows with the same candidates; '
      f'{"check 0 met" if differ == 0 else "check 0 NOT met"}')
