(** * Theorem 1 (Freedman, Shah & Dragan 2020, Sec. 6.1), for every finite support.

    Sets of choices are an abstract type [A] (any representation: lists, finite sets ...).
    A symmetric distribution D is a finite support [S : list (A * A)] of ordered pairs
    without duplicates, closed under the swap, with weights [w] such that [w x y = w y x].
    Values are real numbers (Coq's axiomatised [R] of the standard library). *)

From Coq Require Import Reals Lra List Permutation FinFun.
Import ListNotations.
Open Scope R_scope.

Section SymmetricSum.

Variable A : Type.

Definition swap (p : A * A) : A * A := (snd p, fst p).

Fixpoint sumR (l : list R) : R :=
  match l with
  | [] => 0
  | x :: t => x + sumR t
  end.

Lemma sumR_perm : forall l l', Permutation l l' -> sumR l = sumR l'.
Proof.
  intros l l' HP; induction HP; simpl; lra.
Qed.

Lemma sumR_opp : forall (g : A * A -> R) (l : list (A * A)),
  sumR (map (fun p => - g p) l) = - sumR (map g l).
Proof.
  intros g l; induction l as [|p t IH]; simpl; [lra | rewrite IH; lra].
Qed.

Lemma sumR_ext : forall (g h : A * A -> R) (l : list (A * A)),
  (forall p, In p l -> g p = h p) -> sumR (map g l) = sumR (map h l).
Proof.
  intros g h l; induction l as [|p t IH]; intros Heq; simpl; [reflexivity|].
  rewrite (Heq p (or_introl eq_refl)), IH; [reflexivity|].
  intros q Hq; apply Heq; right; exact Hq.
Qed.

Lemma swap_injective : Injective swap.
Proof.
  intros [a b] [c d] H; unfold swap in H; simpl in H; inversion H; reflexivity.
Qed.

Lemma swap_involutive : forall p, swap (swap p) = p.
Proof. intros [a b]; reflexivity. Qed.

(** A duplicate-free support closed under the swap is a permutation of its image. *)
Lemma swap_permutation : forall S : list (A * A),
  NoDup S -> (forall p, In p S -> In (swap p) S) -> Permutation S (map swap S).
Proof.
  intros S Hnd Hcl.
  apply NoDup_Permutation; [exact Hnd | apply Injective_map_NoDup; [apply swap_injective | exact Hnd] |].
  intros p; split; intros Hp.
  - rewrite <- (swap_involutive p); apply in_map; apply Hcl; exact Hp.
  - apply in_map_iff in Hp; destruct Hp as [q [Hq Hin]]; subst p; apply Hcl; exact Hin.
Qed.

(** The weighted sum of a function that is anti-symmetric on a swap-closed support is 0. *)
Lemma antisymmetric_sum_zero : forall (S : list (A * A)) (g : A * A -> R),
  NoDup S -> (forall p, In p S -> In (swap p) S) ->
  (forall p, In p S -> g (swap p) = - g p) ->
  sumR (map g S) = 0.
Proof.
  intros S g Hnd Hcl Hanti.
  assert (E1 : sumR (map g S) = sumR (map g (map swap S))).
  { apply sumR_perm; apply Permutation_map; apply swap_permutation; assumption. }
  rewrite map_map in E1.
  rewrite (sumR_ext (fun x => g (swap x)) (fun x => - g x) S Hanti) in E1.
  rewrite sumR_opp in E1; lra.
Qed.

(** ** Theorem 1, abstract form.
    [choice x y] is the human's choice in the orientation <C_R = x, C_H = y> (it may depend on
    both sets, as the optimal human's tie rule does).  [f] is any measure that is
    anti-symmetric whenever the human's choice is the same in both orientations. *)
Theorem theorem1_weighted_sum_zero :
  forall (X : Type) (choice : A -> A -> X) (S : list (A * A)) (w : A -> A -> R)
         (f : A -> A -> R),
  NoDup S ->
  (forall p, In p S -> In (swap p) S) ->
  (forall x y, w x y = w y x) ->
  (forall x y, choice x y = choice y x -> f x y = - f y x) ->
  (forall x y, In (x, y) S -> choice x y = choice y x) ->
  sumR (map (fun p => w (fst p) (snd p) * f (fst p) (snd p)) S) = 0.
Proof.
  intros X choice S w f Hnd Hcl Hw Hf Hshared.
  apply antisymmetric_sum_zero; [exact Hnd | exact Hcl |].
  intros [x y] Hin; simpl.
  rewrite (Hw y x), (Hf y x); [lra |].
  symmetry; apply Hshared; exact Hin.
Qed.

(** The expectation (weighted sum over the total weight) is then 0 as well. *)
Corollary theorem1_expectation_zero :
  forall (X : Type) (choice : A -> A -> X) (S : list (A * A)) (w : A -> A -> R)
         (f : A -> A -> R),
  NoDup S ->
  (forall p, In p S -> In (swap p) S) ->
  (forall x y, w x y = w y x) ->
  (forall x y, choice x y = choice y x -> f x y = - f y x) ->
  (forall x y, In (x, y) S -> choice x y = choice y x) ->
  sumR (map (fun p => w (fst p) (snd p) * f (fst p) (snd p)) S)
    / sumR (map (fun p => w (fst p) (snd p)) S) = 0.
Proof.
  intros X choice S w f Hnd Hcl Hw Hf Hshared.
  rewrite (theorem1_weighted_sum_zero X choice S w f Hnd Hcl Hw Hf Hshared).
  unfold Rdiv; apply Rmult_0_l.
Qed.

End SymmetricSum.

(** ** Regret and entropy change are anti-symmetric (SPEC 2.5), from their definitions.
    [belief C c] is the robot's posterior after seeing choice [c] from the set [C];
    [plan] maps a belief to a plan (e.g. plan with the mean parameters); [ret] scores a plan
    with the true reward; [H] is the entropy of a belief.  All four are abstract functions:
    nothing is assumed about them. *)
Section Measures.

Variables (A X Belief Plan : Type).
Variable choice : A -> A -> X.          (* choice C_R C_H: the human's choice from C_H *)
Variable belief : A -> X -> Belief.     (* B(. | c, C) *)
Variable plan : Belief -> Plan.
Variable ret : Plan -> R.               (* r_theta*(xi*(.)) *)
Variable H : Belief -> R.

(** regret(C_R, C_H) = ret(plan(B(c_H, C_H))) - ret(plan(B(c_H, C_R))), c_H = choice C_R C_H *)
Definition regret (CR CH : A) : R :=
  let c := choice CR CH in ret (plan (belief CH c)) - ret (plan (belief CR c)).

(** dH(C_R, C_H) = H(B(c_H, C_H)) - H(B(c_H, C_R)) *)
Definition entropy_change (CR CH : A) : R :=
  let c := choice CR CH in H (belief CH c) - H (belief CR c).

Theorem regret_antisymmetric : forall CR CH,
  choice CR CH = choice CH CR -> regret CR CH = - regret CH CR.
Proof.
  intros CR CH Hc; unfold regret; simpl; rewrite <- Hc; lra.
Qed.

Theorem entropy_change_antisymmetric : forall CR CH,
  choice CR CH = choice CH CR -> entropy_change CR CH = - entropy_change CH CR.
Proof.
  intros CR CH Hc; unfold entropy_change; simpl; rewrite <- Hc; lra.
Qed.

(** Theorem 1 for regret and entropy change: the D-weighted sums are 0. *)
Corollary expected_regret_zero :
  forall (S : list (A * A)) (w : A -> A -> R),
  NoDup S -> (forall p, In p S -> In (swap A p) S) -> (forall x y, w x y = w y x) ->
  (forall x y, In (x, y) S -> choice x y = choice y x) ->
  sumR (map (fun p => w (fst p) (snd p) * regret (fst p) (snd p)) S) = 0.
Proof.
  intros S w Hnd Hcl Hw Hs.
  exact (theorem1_weighted_sum_zero A X choice S w regret Hnd Hcl Hw
           regret_antisymmetric Hs).
Qed.

Corollary expected_entropy_change_zero :
  forall (S : list (A * A)) (w : A -> A -> R),
  NoDup S -> (forall p, In p S -> In (swap A p) S) -> (forall x y, w x y = w y x) ->
  (forall x y, In (x, y) S -> choice x y = choice y x) ->
  sumR (map (fun p => w (fst p) (snd p) * entropy_change (fst p) (snd p)) S) = 0.
Proof.
  intros S w Hnd Hcl Hw Hs.
  exact (theorem1_weighted_sum_zero A X choice S w entropy_change Hnd Hcl Hw
           entropy_change_antisymmetric Hs).
Qed.

End Measures.

