# Session 24 (issue 22): what abandoning a restart early would buy, from the traces that
# trace_instrumentation.diff prints (TRACE=1; an "IT evaluations violation objective" line per
# accepted iterate, a "TRACE ..." line per restart). A restart is abandoned at its first accepted
# iterate with at least E evaluations if its constraint violation there is above V; the time after
# that point is removed and a feasible restart abandoned is lost. Run: python3 abandonment_rule.py
# box spray cylinder flashlight (reads /tmp/cg/tr_<object>.txt).
import sys
def load(fn):
    atts=[]; cur=[]
    for line in open(fn):
        t=line.split()
        if t[0]=='IT': cur.append((int(t[1]),float(t[2])))
        elif t[0]=='TRACE':
            atts.append(dict(feas=int(t[3]),evals=int(t[5]),us=float(t[13]),traj=cur)); cur=[]
    return atts
objs=sys.argv[1:]
data={o:load(f'/tmp/cg/tr_{o}.txt') for o in objs}
for E in [20,30,40,60]:
  for V in [0.3,0.1,0.03,0.01]:
    out=[]
    for o,atts in data.items():
        T=sum(a['us'] for a in atts); F=sum(a['feas'] for a in atts)
        saved=0; lost=0
        for a in atts:
            for ev,vi in a['traj']:
                if ev>=E:
                    if vi>V:
                        saved+=a['us']*(1-ev/a['evals']) if a['evals']>0 else 0
                        lost+=a['feas']
                    break
        out.append(f"{o[:5]} {T/F/1e3:.2f}->{(T-saved)/max(1,F-lost)/1e3:.2f} lost {lost}/{F}")
    print(f"E={E} V={V}: "+"  ".join(out))
