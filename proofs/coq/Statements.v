(** * Pinned statements: every theorem csmisspec verify reports, with the statement it must have.

    [Check (name : statement).] fails unless the compiled theorem's type is convertible to the
    statement written here, so weakening a theorem (a [False ->] premise, a [\/ True]
    conclusion) makes verify FAIL even when its proof still compiles.  Regenerate a line with
    [Check name.] only when a statement is deliberately changed, and say so in the commit. *)

From Coq Require Import Reals QArith List Sorting.Sorted.
From CsmisspecProofs Require Import Theorem1 Countable Classification TieClasses Composed
  Boltzmann.
Import ListNotations.

Open Scope R_scope.

Check (theorem1_weighted_sum_zero
  : forall (A X : Type) (choice : A -> A -> X) (S : list (A * A)) (w f : A -> A -> R),
    NoDup S ->
    (forall p : A * A, In p S -> In (swap A p) S) ->
    (forall x y : A, w x y = w y x) ->
    (forall x y : A, choice x y = choice y x -> f x y = - f y x) ->
    (forall x y : A, In (x, y) S -> choice x y = choice y x) ->
    sumR (map (fun p : A * A => w (fst p) (snd p) * f (fst p) (snd p)) S) = 0).
Check (theorem1_expectation_zero
  : forall (A X : Type) (choice : A -> A -> X) (S : list (A * A)) (w f : A -> A -> R),
    NoDup S ->
    (forall p : A * A, In p S -> In (swap A p) S) ->
    (forall x y : A, w x y = w y x) ->
    (forall x y : A, choice x y = choice y x -> f x y = - f y x) ->
    (forall x y : A, In (x, y) S -> choice x y = choice y x) ->
    sumR (map (fun p : A * A => w (fst p) (snd p) * f (fst p) (snd p)) S) /
    sumR (map (fun p : A * A => w (fst p) (snd p)) S) = 0).
Check (theorem1_countable
  : forall (A X : Type) (choice : A -> A -> X) (s : nat -> A * A) (sigma : nat -> nat)
      (w f : A -> A -> R) (l : R),
    (forall m n : nat, s m = s n -> m = n) ->
    (forall n : nat, s (sigma n) = swap A (s n)) ->
    (forall x y : A, w x y = w y x) ->
    (forall x y : A, choice x y = choice y x -> f x y = - f y x) ->
    (forall n : nat, choice (fst (s n)) (snd (s n)) = choice (snd (s n)) (fst (s n))) ->
    infinite_sum (fun n : nat => Rabs (w (fst (s n)) (snd (s n)) * f (fst (s n)) (snd (s n)))) l ->
    infinite_sum (fun n : nat => w (fst (s n)) (snd (s n)) * f (fst (s n)) (snd (s n))) 0).
Check (regret_antisymmetric
  : forall (A X Belief Plan : Type) (choice : A -> A -> X) (belief : A -> X -> Belief)
      (plan : Belief -> Plan) (ret : Plan -> R) (CR CH : A),
    choice CR CH = choice CH CR ->
    regret A X Belief Plan choice belief plan ret CR CH =
    - regret A X Belief Plan choice belief plan ret CH CR).
Check (entropy_change_antisymmetric
  : forall (A X Belief : Type) (choice : A -> A -> X) (belief : A -> X -> Belief)
      (H : Belief -> R) (CR CH : A),
    choice CR CH = choice CH CR ->
    entropy_change A X Belief choice belief H CR CH =
    - entropy_change A X Belief choice belief H CH CR).
Check (expected_regret_zero
  : forall (A X Belief Plan : Type) (choice : A -> A -> X) (belief : A -> X -> Belief)
      (plan : Belief -> Plan) (ret : Plan -> R) (S : list (A * A)) (w : A -> A -> R),
    NoDup S ->
    (forall p : A * A, In p S -> In (swap A p) S) ->
    (forall x y : A, w x y = w y x) ->
    (forall x y : A, In (x, y) S -> choice x y = choice y x) ->
    sumR
      (map
         (fun p : A * A =>
          w (fst p) (snd p) * regret A X Belief Plan choice belief plan ret (fst p) (snd p)) S) =
    0).
Check (expected_entropy_change_zero
  : forall (A X Belief : Type) (choice : A -> A -> X) (belief : A -> X -> Belief)
      (H : Belief -> R) (S : list (A * A)) (w : A -> A -> R),
    NoDup S ->
    (forall p : A * A, In p S -> In (swap A p) S) ->
    (forall x y : A, w x y = w y x) ->
    (forall x y : A, In (x, y) S -> choice x y = choice y x) ->
    sumR
      (map
         (fun p : A * A =>
          w (fst p) (snd p) * entropy_change A X Belief choice belief H (fst p) (snd p)) S) = 0).
Check (c3_c9_zero
  : forall (X : Type) (eq_dec : forall x y : X, {x = y} + {x <> y}) 
      (v : X -> Q) (tol : Q) (lt : X -> X -> Prop),
    (forall x : X, ~ lt x x) ->
    (forall x y z : X, lt x y -> lt y z -> lt x z) ->
    forall (Belief Plan : Type) (belief : list X -> option X -> Belief) 
      (plan : Belief -> Plan) (ret : Plan -> R) (Hent : Belief -> R)
      (S : list (list X * list X)) (w : list X -> list X -> R),
    NoDup S ->
    (forall p : list X * list X, In p S -> In (swap (list X) p) S) ->
    (forall x y : list X, w x y = w y x) ->
    admissible X eq_dec v tol lt S ->
    sumR
      (map
         (fun p : list X * list X =>
          w (fst p) (snd p) *
          regret (list X) (option X) Belief Plan (optimal X eq_dec v tol) belief plan ret
            (fst p) (snd p)) S) = 0 /\
    sumR
      (map
         (fun p : list X * list X =>
          w (fst p) (snd p) *
          entropy_change (list X) (option X) Belief (optimal X eq_dec v tol) belief Hent 
            (fst p) (snd p)) S) = 0).
Check (boltzmann_worst_at_most_uniform
  : forall (X : Type) (v : X -> R) (beta : R) (c : X) (C : list X),
    In c C ->
    0 <= beta -> (forall y : X, In y C -> v c <= v y) -> P X v beta c C <= 1 / INR (length C)).
Check (boltzmann_strictly_worst_below_uniform
  : forall (X : Type) (v : X -> R) (beta : R),
    (forall x y : X, {x = y} + {x <> y}) ->
    forall (c : X) (C : list X),
    In c C ->
    0 < beta ->
    (forall y : X, In y C -> y <> c -> v c < v y) ->
    (exists y : X, In y C /\ y <> c) -> P X v beta c C < 1 / INR (length C)).

Close Scope R_scope.
Open Scope Q_scope.

Check (b1_empty
  : forall (X : Type) (eq_dec : forall x y : X, {x = y} + {x <> y}) 
      (ge : X -> X -> bool) (R H : list X) (c : X), classify X eq_dec ge R H c <> B D1).
Check (classify_total
  : forall (X : Type) (eq_dec : forall x y : X, {x = y} + {x <> y}) 
      (ge : X -> X -> bool) (R H : list X) (c : X),
    In c H ->
    classify X eq_dec ge R H c <> DETECTABLE ->
    In (classify X eq_dec ge R H c) [A D1; A D2; A D3; B D2; B D3; EXACT; UNCLASSIFIED]).
Check (optimal_never_unclassified
  : forall (X : Type) (eq_dec : forall x y : X, {x = y} + {x <> y}) (ge : X -> X -> bool),
    (forall x y z : X, ge x y = true -> ge y z = true -> ge x z = true) ->
    (forall x y : X, ge x y = true \/ ge y x = true) ->
    forall (R H : list X) (c : X),
    hchoice X eq_dec ge R H = Some c -> classify X eq_dec ge R H c <> UNCLASSIFIED).
Check (c9_shared_choice
  : forall (X : Type) (eq_dec : forall x y : X, {x = y} + {x <> y}) (ge : X -> X -> bool),
    (forall x y z : X, ge x y = true -> ge y z = true -> ge x z = true) ->
    forall lt : X -> X -> Prop,
    (forall x : X, ~ lt x x) ->
    (forall x y z : X, lt x y -> lt y z -> lt x z) ->
    forall (Cx Cy : list X) (a b : X),
    StronglySorted lt Cx ->
    StronglySorted lt Cy ->
    hchoice X eq_dec ge Cy Cx = Some a ->
    hchoice X eq_dec ge Cx Cy = Some b -> In a Cy -> In b Cx -> a = b).
Check (c9_exact_Q
  : forall (X : Type) (eq_dec : forall x y : X, {x = y} + {x <> y}) 
      (v : X -> Q) (lt : X -> X -> Prop),
    (forall x : X, ~ lt x x) ->
    (forall x y z : X, lt x y -> lt y z -> lt x z) ->
    forall (Cx Cy : list X) (a b : X),
    StronglySorted lt Cx ->
    StronglySorted lt Cy ->
    hchoice X eq_dec (ge_Q v) Cy Cx = Some a ->
    hchoice X eq_dec (ge_Q v) Cx Cy = Some b -> In a Cy -> In b Cx -> a = b).
Check (c9_tie_classes
  : forall (X : Type) (eq_dec : forall x y : X, {x = y} + {x <> y}) 
      (cls : X -> nat) (lt : X -> X -> Prop),
    (forall x : X, ~ lt x x) ->
    (forall x y z : X, lt x y -> lt y z -> lt x z) ->
    forall (Cx Cy : list X) (a b : X),
    StronglySorted lt Cx ->
    StronglySorted lt Cy ->
    hchoice X eq_dec (ge_cls cls) Cy Cx = Some a ->
    hchoice X eq_dec (ge_cls cls) Cx Cy = Some b -> In a Cy -> In b Cx -> a = b).
Check (c7_strictly_worst_is_B3
  : forall (X : Type) (eq_dec : forall x y : X, {x = y} + {x <> y}) (ge : X -> X -> bool),
    (forall x y z : X, ge x y = true -> ge y z = true -> ge x z = true) ->
    (forall x y : X, ge x y = true \/ ge y x = true) ->
    forall (R H : list X) (c : X),
    In c H ->
    is_max X ge c H = true ->
    In c R ->
    (exists r : X, In r R /\ r <> c) ->
    (forall r : X, In r R -> r <> c -> ge c r = false) ->
    (exists h : X, In h H /\ h <> c) -> classify X eq_dec ge R H c = B D3).
Check (c7_optimal_human
  : forall (X : Type) (eq_dec : forall x y : X, {x = y} + {x <> y}) (ge : X -> X -> bool),
    (forall x y z : X, ge x y = true -> ge y z = true -> ge x z = true) ->
    (forall x y : X, ge x y = true \/ ge y x = true) ->
    forall (R H : list X) (c : X),
    hchoice X eq_dec ge R H = Some c ->
    In c R ->
    (exists r : X, In r R /\ r <> c) ->
    (forall r : X, In r R -> r <> c -> ge c r = false) ->
    (exists h : X, In h H /\ h <> c) -> classify X eq_dec ge R H c = B D3).
Check (c7_singleton_is_B2
  : forall (X : Type) (eq_dec : forall x y : X, {x = y} + {x <> y}) (ge : X -> X -> bool),
    (forall x y z : X, ge x y = true -> ge y z = true -> ge x z = true) ->
    (forall x y : X, ge x y = true \/ ge y x = true) ->
    forall (R : list X) (c : X),
    In c R ->
    (exists r : X, In r R /\ r <> c) ->
    (forall r : X, In r R -> r <> c -> ge c r = false) ->
    hchoice X eq_dec ge R [c] = Some c /\ classify X eq_dec ge R [c] c = B D2).
Check (tie_class_perm
  : forall (tol : Q) (vals1 vals2 : list Q) (q : Q),
    Permutation.Permutation vals1 vals2 -> tie_class tol vals1 q = tie_class tol vals2 q).
Check (ge_tie_swap
  : forall (X : Type) (v : X -> Q) (tol : Q) (R H : list X) (x y : X),
    ge_tie v tol R H x y = ge_tie v tol H R x y).
Check (tie_class_mono
  : forall (tol : Q) (vals : list Q) (a b : Q),
    In a vals -> In b vals -> b <= a -> (tie_class tol vals a <= tie_class tol vals b)%nat).
Check (tie_class_strict_0
  : forall (vals : list Q) (a b : Q),
    In a vals -> In b vals -> b < a -> (tie_class 0 vals a < tie_class 0 vals b)%nat).
Check (c9_spec_tie_classes
  : forall (X : Type) (eq_dec : forall x y : X, {x = y} + {x <> y}) 
      (v : X -> Q) (tol : Q) (lt : X -> X -> Prop),
    (forall x : X, ~ lt x x) ->
    (forall x y z : X, lt x y -> lt y z -> lt x z) ->
    forall (Cx Cy : list X) (a b : X),
    StronglySorted lt Cx ->
    StronglySorted lt Cy ->
    hchoice X eq_dec (ge_tie v tol Cy Cx) Cy Cx = Some a ->
    hchoice X eq_dec (ge_tie v tol Cx Cy) Cx Cy = Some b -> In a Cy -> In b Cx -> a = b).
Check (c7_spec_tol0
  : forall (X : Type) (eq_dec : forall x y : X, {x = y} + {x <> y}) 
      (v : X -> Q) (R H : list X) (c : X),
    hchoice X eq_dec (ge_tie v 0 R H) R H = Some c ->
    In c R ->
    (exists r : X, In r R /\ r <> c) ->
    (forall r : X, In r R -> r <> c -> v c < v r) ->
    (exists h : X, In h H /\ h <> c) -> classify X eq_dec (ge_tie v 0 R H) R H c = B D3).
Check (c7_singleton_spec_tol0
  : forall (X : Type) (eq_dec : forall x y : X, {x = y} + {x <> y}) 
      (v : X -> Q) (R : list X) (c : X),
    In c R ->
    (exists r : X, In r R /\ r <> c) ->
    (forall r : X, In r R -> r <> c -> v c < v r) ->
    hchoice X eq_dec (ge_tie v 0 R [c]) R [c] = Some c /\
    classify X eq_dec (ge_tie v 0 R [c]) R [c] c = B D2).

(** ** The definitions those statements name, pinned by conversion ([eq_refl]).  [classify],
    [hchoice] and [ge_tie] are held to the package by proof_differential instead. *)

Close Scope Q_scope.
Open Scope R_scope.

Definition pin_regret : regret =
  fun (A X Belief Plan : Type) (choice : A -> A -> X) (belief : A -> X -> Belief)
    (plan : Belief -> Plan) (ret : Plan -> R) (CR CH : A) =>
  let c := choice CR CH in ret (plan (belief CH c)) - ret (plan (belief CR c)) := eq_refl.
Definition pin_entropy_change : entropy_change =
  fun (A X Belief : Type) (choice : A -> A -> X) (belief : A -> X -> Belief)
    (H : Belief -> R) (CR CH : A) =>
  let c := choice CR CH in H (belief CH c) - H (belief CR c) := eq_refl.
Definition pin_P : P =
  fun (X : Type) (v : X -> R) (beta : R) (c : X) (C : list X) => exp (beta * v c) / Z X v beta C
  := eq_refl.
Definition pin_Z_nil : forall (X : Type) (v : X -> R) (beta : R), Z X v beta [] = 0 :=
  fun _ _ _ => eq_refl.
Definition pin_Z_cons : forall (X : Type) (v : X -> R) (beta : R) (x : X) (t : list X),
  Z X v beta (x :: t) = exp (beta * v x) + Z X v beta t := fun _ _ _ _ _ => eq_refl.

Close Scope R_scope.
Open Scope Q_scope.

Definition pin_optimal : optimal =
  fun (X : Type) (eq_dec : forall x y : X, {x = y} + {x <> y}) (v : X -> Q) (tol : Q)
    (CR CH : list X) => hchoice X eq_dec (ge_tie v tol CR CH) CR CH := eq_refl.
Definition pin_not_detectable : not_detectable =
  fun (X : Type) (eq_dec : forall x y : X, {x = y} + {x <> y}) (v : X -> Q) (tol : Q)
    (CR CH : list X) => exists c : X, optimal X eq_dec v tol CR CH = Some c /\ In c CR
  := eq_refl.
Definition pin_admissible : admissible =
  fun (X : Type) (eq_dec : forall x y : X, {x = y} + {x <> y}) (v : X -> Q) (tol : Q)
    (lt : X -> X -> Prop) (S : list (list X * list X)) =>
  forall x y : list X,
  In (x, y) S -> StronglySorted lt x /\ StronglySorted lt y /\ not_detectable X eq_dec v tol x y
  := eq_refl.
