(** * The Boltzmann bound of C7 (paper Eq. 1), for every size of C_R.

    P(c | theta, C) = exp(beta v(c)) / sum_{c' in C} exp(beta v(c')), with v : X -> R any real
    reward, beta >= 0, C a list (rows with equal rewards count separately, SPEC 2.3).
    If c is a worst element of C (v c <= v c' for every c' in C), then
    P(c | theta, C) <= 1 / |C|; if moreover c is strictly worst, beta > 0 and |C| >= 2 (c
    occurring once), the bound is strict. *)

From Coq Require Import Reals Lra List.
Import ListNotations.
Open Scope R_scope.

Section Boltzmann.

Variable X : Type.
Variable v : X -> R.
Variable beta : R.
Variable eq_dec : forall x y : X, {x = y} + {x <> y}.

Fixpoint Z (C : list X) : R :=
  match C with
  | [] => 0
  | x :: t => exp (beta * v x) + Z t
  end.

Definition P (c : X) (C : list X) : R := exp (beta * v c) / Z C.

Lemma exp_le : forall a b, a <= b -> exp a <= exp b.
Proof.
  intros a b [Hlt|Heq]; [left; apply exp_increasing; exact Hlt | right; rewrite Heq; reflexivity].
Qed.

Lemma Z_lower : forall c C, 0 <= beta -> (forall y, In y C -> v c <= v y) ->
  INR (length C) * exp (beta * v c) <= Z C.
Proof.
  intros c C Hb; induction C as [|x t IH]; intros Hw; [simpl; lra|].
  change (length (x :: t)) with (S (length t)); rewrite S_INR; cbn [Z].
  assert (Hx : exp (beta * v c) <= exp (beta * v x)).
  { apply exp_le, Rmult_le_compat_l; [exact Hb | apply Hw; left; reflexivity]. }
  assert (Ht := IH (fun y Hy => Hw y (or_intror Hy))).
  lra.
Qed.

Theorem boltzmann_worst_at_most_uniform : forall c C,
  In c C -> 0 <= beta -> (forall y, In y C -> v c <= v y) ->
  P c C <= 1 / INR (length C).
Proof.
  intros c C Hin Hb Hw.
  assert (Hn : 0 < INR (length C)).
  { apply lt_0_INR; destruct C; [contradiction | simpl; apply Nat.lt_0_succ]. }
  assert (He := exp_pos (beta * v c)).
  assert (Hz := Z_lower c C Hb Hw).
  unfold P, Rdiv; rewrite Rmult_1_l.
  assert (HZ : 0 < Z C) by (assert (0 < INR (length C) * exp (beta * v c)) by
    (apply Rmult_lt_0_compat; assumption); lra).
  apply (Rmult_le_reg_l (INR (length C) * Z C)); [apply Rmult_lt_0_compat; assumption|].
  replace (INR (length C) * Z C * (exp (beta * v c) * / Z C))
    with (INR (length C) * exp (beta * v c)) by (field; lra).
  replace (INR (length C) * Z C * / INR (length C)) with (Z C) by (field; lra).
  exact Hz.
Qed.

(** Strict form: c strictly worst (every other element strictly better), beta > 0, and C
    holds c once and at least one other element. *)
Lemma Z_lower_strict : forall c C, 0 < beta ->
  (forall y, In y C -> y <> c -> v c < v y) -> (forall y, In y C -> v c <= v y) ->
  (exists y, In y C /\ y <> c) ->
  INR (length C) * exp (beta * v c) < Z C.
Proof.
  intros c C Hb Hs Hw; induction C as [|x t IH]; intros [y [Hy Hyc]]; [destruct Hy|].
  change (length (x :: t)) with (S (length t)); rewrite S_INR; cbn [Z].
  assert (Hle : INR (length t) * exp (beta * v c) <= Z t).
  { apply Z_lower; [lra | intros z Hz; apply Hw; right; exact Hz]. }
  assert (Hx : exp (beta * v c) <= exp (beta * v x)).
  { apply exp_le, Rmult_le_compat_l; [lra | apply Hw; left; reflexivity]. }
  destruct Hy as [Hy|Hy].
  - subst y. assert (Hlt : exp (beta * v c) < exp (beta * v x)).
    { apply exp_increasing, Rmult_lt_compat_l; [exact Hb | apply Hs; [left; reflexivity | exact Hyc]]. }
    lra.
  - assert (Ht : INR (length t) * exp (beta * v c) < Z t).
    { apply IH; [intros z Hz Hzc; apply Hs; [right; exact Hz | exact Hzc]
               | intros z Hz; apply Hw; right; exact Hz | exists y; split; assumption]. }
    lra.
Qed.

Theorem boltzmann_strictly_worst_below_uniform : forall c C,
  In c C -> 0 < beta ->
  (forall y, In y C -> y <> c -> v c < v y) -> (exists y, In y C /\ y <> c) ->
  P c C < 1 / INR (length C).
Proof.
  intros c C Hin Hb Hs Hex.
  assert (Hw : forall y, In y C -> v c <= v y).
  { intros y Hy; destruct (eq_dec y c) as [E|E]; [subst; lra | left; apply Hs; assumption]. }
  assert (Hn : 0 < INR (length C)).
  { apply lt_0_INR; destruct C; [contradiction | simpl; apply Nat.lt_0_succ]. }
  assert (He := exp_pos (beta * v c)).
  assert (Hz := Z_lower_strict c C Hb Hs Hw Hex).
  unfold P, Rdiv; rewrite Rmult_1_l.
  assert (HZ : 0 < Z C) by (assert (0 < INR (length C) * exp (beta * v c)) by
    (apply Rmult_lt_0_compat; assumption); lra).
  apply (Rmult_lt_reg_l (INR (length C) * Z C)); [apply Rmult_lt_0_compat; assumption|].
  replace (INR (length C) * Z C * (exp (beta * v c) * / Z C))
    with (INR (length C) * exp (beta * v c)) by (field; lra).
  replace (INR (length C) * Z C * / INR (length C)) with (Z C) by (field; lra).
  exact Hz.
Qed.

End Boltzmann.

