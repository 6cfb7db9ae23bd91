(** * C3/C9 composed: Theorem 1 for the optimal human of SPEC 2.2, in one theorem.

    The optimal human's choice [optimal CR CH] uses the tie classes of [TieClasses.v] over
    the tuple's own union, for any tolerance.  On a symmetric distribution (a duplicate-free,
    swap-closed support with symmetric weights) whose tuples are all non-DETECTABLE, with
    every set listed in one master order, the expected regret and the expected entropy
    change are exactly zero, whatever the robot's belief update, planner, return and entropy
    (abstract functions). *)

From Coq Require Import Reals List QArith Sorting.Sorted.
From CsmisspecProofs Require Import Theorem1 Classification TieClasses.
Import ListNotations.

Section Composed.

Variable X : Type.
Variable eq_dec : forall x y : X, {x = y} + {x <> y}.
Variable v : X -> Q.
Variable tol : Q.
Variable lt : X -> X -> Prop.
Hypothesis lt_irrefl : forall x, ~ lt x x.
Hypothesis lt_trans : forall x y z, lt x y -> lt y z -> lt x z.

(** The optimal human's choice in the orientation <C_R = CR, C_H = CH>. *)
Definition optimal (CR CH : list X) : option X := hchoice X eq_dec (ge_tie v tol CR CH) CR CH.

(** The tuple <C_R = CR, C_H = CH> is not DETECTABLE: the human's choice lies in C_R. *)
Definition not_detectable (CR CH : list X) : Prop := exists c, optimal CR CH = Some c /\ In c CR.

(** The support's premises: sets listed in master order, tuples not DETECTABLE. *)
Definition admissible (S : list (list X * list X)) : Prop :=
  forall x y, In (x, y) S -> StronglySorted lt x /\ StronglySorted lt y /\ not_detectable x y.

Lemma optimal_shared : forall S, (forall p, In p S -> In (swap _ p) S) -> admissible S ->
  forall x y, In (x, y) S -> optimal x y = optimal y x.
Proof.
  intros S Hcl Hs x y Hin.
  destruct (Hs x y Hin) as [Sx [Sy [a [Ha HaX]]]].
  destruct (Hs y x (Hcl (x, y) Hin)) as [_ [_ [b [Hb HbY]]]].
  rewrite Ha, Hb; f_equal.
  exact (c9_spec_tie_classes X eq_dec v tol lt lt_irrefl lt_trans y x a b Sy Sx Ha Hb HaX HbY).
Qed.

Theorem c3_c9_zero : forall (Belief Plan : Type) (belief : list X -> option X -> Belief)
  (plan : Belief -> Plan) (ret : Plan -> R) (Hent : Belief -> R)
  (S : list (list X * list X)) (w : list X -> list X -> R),
  NoDup S -> (forall p, In p S -> In (swap _ p) S) -> (forall x y, w x y = w y x) ->
  admissible S ->
  sumR (map (fun p => (w (fst p) (snd p) *
                       regret _ _ _ _ optimal belief plan ret (fst p) (snd p))%R) S) = 0%R /\
  sumR (map (fun p => (w (fst p) (snd p) *
                       entropy_change _ _ _ optimal belief Hent (fst p) (snd p))%R) S) = 0%R.
Proof.
  intros Belief Plan belief plan ret Hent S w Hnd Hcl Hw Hs.
  assert (Hsh := optimal_shared S Hcl Hs).
  split.
  - exact (expected_regret_zero _ _ _ _ optimal belief plan ret S w Hnd Hcl Hw Hsh).
  - exact (expected_entropy_change_zero _ _ _ optimal belief Hent S w Hnd Hcl Hw Hsh).
Qed.

End Composed.
