/*
 * manager.pml -- Algorithm 1 of Singh & Saha, "An Online Planning Framework
 * for Multi-Robot Systems with LTL Specification" (Sec. III-A), as a Promela
 * model for Spin. Checked by proofs/protocol.py (check 4); read
 * docs/theory.md, "Check 4", for what is claimed and why.
 *
 * Two groups: group 0 has two queries (bits 0 and 1 of env[0]/status[0]),
 * group 1 has one query (bit 0 of env[1]). env[g] holds the current psi
 * values of group g's queries; modelling the psi values directly (instead of
 * the sensors they are computed from) lets them change in any combination,
 * an over-approximation of every sensor-level environment.
 *
 * Every plan has a prefix of PRE steps and a suffix loop of SUF steps; its
 * content is abstracted to the ghost plan[g], the status it was planned for.
 *
 * Build-time switches (spin -D...):
 *   PREEMPT        the `preempt` policy: a changed group stops its robots where
 *                  they are and re-plans at once; default: `wait` (the paper's:
 *                  re-plan when the robots finish the current suffix loop).
 *   EVENTS=n       the environment makes at most n changes (default 3).
 *   UNBOUNDED      the environment never has to stop changing: it may flip
 *                  query 1 of group 0 for ever, while query 0 of group 0
 *                  stays true and group 1's query stays at its initial value.
 *   CLAIM_WAIT     assert the `wait` promise: a plan is replaced only after its
 *                  robots completed one suffix loop.
 *   CLAIM_PREEMPT  assert the `preempt` promise: no robot step of an outdated
 *                  plan once the manager has seen the change.
 *   MUT_NO_STATUS, MUT_NO_REPLAN, MUT_NO_READY, MUT_NO_READY_RESET,
 *   MUT_NO_FREE, MUT_NO_STOP
 *                  mutations: remove one flag update (the tests check that
 *                  each one makes some claim fail).
 */

#ifndef EVENTS
#define EVENTS 3
#endif
#define NG 2
#define PRE 1
#define SUF 2
#define LEN (PRE + SUF)

byte env[NG];      /* psi values of the queries of each group, one bit each */
byte status[NG];   /* Algorithm 1: status_p[k], one bit per query */
bool replan[NG];   /* Algorithm 1: replan_p */
bool ready[NG];    /* Algorithm 1: ready_p */
bool free[NG];     /* dispatcher.free(omega_p): robots at a loop boundary, or stopped */
bool go[NG];       /* manager -> dispatcher: run the (new or previous) plan */
bool stop[NG];     /* preempt only: manager -> dispatcher: stop where you are */
byte pc[NG];       /* robots' progress: 0..PRE-1 prefix, PRE..LEN-1 suffix */
byte plan[NG];     /* ghost: the status the executing plan was computed from */
bool looped[NG];   /* ghost: the executing plan completed a suffix loop */
bool served;       /* ghost: a suffix loop serving query 0 of group 0 just ended */
byte budget = EVENTS;

#ifdef UNBOUNDED
#define TAKE skip
#else
#define TAKE budget--
#endif

proctype Environment()
{
end_env:
    do
#ifndef UNBOUNDED
    :: budget > 0 -> atomic { TAKE; env[0] = env[0] ^ 1 }
#endif
    :: budget > 0 -> atomic { TAKE; env[0] = env[0] ^ 2 }
#ifndef UNBOUNDED
    :: budget > 0 -> atomic { TAKE; env[1] = env[1] ^ 1 }
#endif
    :: break
    od
}

proctype Manager(byte g)
{
    byte snap;
    do
    :: /* line 5, update_flags(): woken when a sensor or the dispatcher changed */
       atomic {
           (status[g] != env[g] || (free[g] && !ready[g])) ->
           if
           :: status[g] != env[g] ->
#ifndef MUT_NO_STATUS
               status[g] = env[g];
#endif
#ifndef MUT_NO_REPLAN
               replan[g] = true;
#endif
#if defined(PREEMPT) && !defined(MUT_NO_STOP)
               stop[g] = true;
#endif
               skip
           :: else -> skip
           fi;
           if
#ifndef MUT_NO_READY
           :: free[g] -> ready[g] = true
#endif
           :: else -> skip
           fi
       }
       /* lines 6-16 */
       if
       :: ready[g] && replan[g] ->
           /* lines 8-13: compute_spec_for_planning(status_p), Planner, replan_p := false */
           atomic {
#ifdef CLAIM_WAIT
               assert(looped[g]);
#endif
               snap = status[g];
               replan[g] = false
           }
           /* lines 14-16: dispatcher(prefix), dispatcher(suffix), ready_p := false */
           atomic {
               plan[g] = snap; snap = 0; pc[g] = 0; looped[g] = false;
               stop[g] = false; free[g] = false; go[g] = true;
#ifndef MUT_NO_READY_RESET
               ready[g] = false
#endif
           }
       :: ready[g] && !replan[g] ->
           /* the plan is still valid: send its suffix again */
           atomic {
               stop[g] = false; free[g] = false; go[g] = true;
#ifndef MUT_NO_READY_RESET
               ready[g] = false
#endif
           }
       :: else -> skip
       fi
    od
}

proctype Dispatcher(byte g)
{
    bool running;
    do
    :: atomic { go[g] -> go[g] = false; running = true }
       do
       :: running ->
           atomic {
               if
               :: stop[g] -> free[g] = true; running = false  /* stop in the current cells */
               :: else ->
#ifdef CLAIM_PREEMPT
                   assert(!replan[g]);
#endif
#ifdef UNBOUNDED
                   served = false;
#endif
                   pc[g]++;
                   if
                   :: pc[g] == LEN ->                          /* end of the suffix loop */
                       pc[g] = PRE; looped[g] = true;
#ifdef UNBOUNDED
                       served = (g == 0 && (plan[0] & 1) != 0);
#endif
#ifndef MUT_NO_FREE
                       free[g] = true;
#endif
                       running = false
                   :: else -> skip
                   fi
               fi
           }
       :: !running -> break
       od
    od
}

init
{
    atomic {
        /* initialize_flags(): status, ready, replan false; robots idle, no plan */
        free[0] = true; free[1] = true; looped[0] = true; looped[1] = true;
#ifdef UNBOUNDED
        if :: env[0] = 1 :: env[0] = 3 fi;
#else
        if :: env[0] = 0 :: env[0] = 1 :: env[0] = 2 :: env[0] = 3 fi;
#endif
        if :: env[1] = 0 :: env[1] = 1 fi;
        run Environment(); run Manager(0); run Manager(1);
        run Dispatcher(0); run Dispatcher(1)
    }
}

/* no lost update: a plan made stale by a change is eventually replaced by one
 * planned from the sensors' values at planning time */
ltl fresh0 { [] ((plan[0] != env[0]) -> <> (plan[0] == env[0])) }
ltl fresh1 { [] ((plan[1] != env[1]) -> <> (plan[1] == env[1])) }
/* settling: eventually the executing plan matches the sensors and stays */
ltl settle0 { <> [] ((plan[0] == env[0]) && !replan[0]) }
ltl settle1 { <> [] ((plan[1] == env[1]) && !replan[1]) }
/* service: suffix loops serving the constant query 0 of group 0 keep completing */
ltl serve { [] <> served }
