(** * Theorem 1 for a countably supported symmetric distribution (absolutely summable).

    The support is enumerated without repetition, [s : nat -> A * A] injective, and closed
    under the swap ([s (sigma n) = swap (s n)] for an index map [sigma]); the weights are
    symmetric and the measure anti-symmetric whenever the human's choice is shared, which it
    is on the support.  If the series of [|w f|] converges, the series of [w f] converges to 0
    (along the enumeration; by absolute convergence, in any order).  A finite support is
    [theorem1_weighted_sum_zero] of [Theorem1.v]. *)
From Coq Require Import Reals Lra List Permutation FinFun Arith Lia Bool.
From CsmisspecProofs Require Import Theorem1.
Import ListNotations.
Open Scope R_scope.

Section Countable.

Variable g : nat -> R.
Variable sigma : nat -> nat.
Hypothesis sigma_inv : forall n, sigma (sigma n) = n.
Hypothesis g_anti : forall n, g (sigma n) = - g n.

Lemma sumR_map_perm : forall l l', Permutation l l' -> sumR (map g l) = sumR (map g l').
Proof. intros l l' P; apply sumR_perm, Permutation_map, P. Qed.

Lemma closed_sum_zero : forall l, NoDup l -> (forall n, In n l -> In (sigma n) l) ->
  sumR (map g l) = 0.
Proof.
  intros l Hnd Hcl.
  assert (Hinj : Injective sigma) by (intros a b E; rewrite <- (sigma_inv a), E, sigma_inv; reflexivity).
  assert (P : Permutation l (map sigma l)).
  { apply NoDup_Permutation; [exact Hnd | apply Injective_map_NoDup; assumption |].
    intros n; split; intros Hn.
    - rewrite <- (sigma_inv n); apply in_map, Hcl, Hn.
    - apply in_map_iff in Hn; destruct Hn as [m [E Hm]]; subst n; apply Hcl, Hm. }
  assert (E : sumR (map g l) = sumR (map g (map sigma l))) by (apply sumR_map_perm, P).
  rewrite map_map in E.
  assert (E2 : sumR (map (fun x => g (sigma x)) l) = - sumR (map g l)).
  { clear E P Hnd Hcl; induction l as [|x t IH]; simpl; [lra | rewrite g_anti, IH; lra]. }
  lra.
Qed.

Lemma sumR_filter : forall (p : nat -> bool) (h : nat -> R) l,
  sumR (map h l) = sumR (map h (filter p l)) + sumR (map h (filter (fun n => negb (p n)) l)).
Proof.
  intros p h l; induction l as [|x t IH]; simpl; [lra|].
  destruct (p x); simpl; rewrite IH; lra.
Qed.

Lemma sumR_abs : forall (h : nat -> R) l, Rabs (sumR (map h l)) <= sumR (map (fun n => Rabs (h n)) l).
Proof.
  intros h l; induction l as [|x t IH]; simpl; [rewrite Rabs_R0; lra|].
  apply (Rle_trans _ (Rabs (h x) + Rabs (sumR (map h t)))); [apply Rabs_triang | lra].
Qed.

Lemma sumR_nonneg_filter_le : forall (h : nat -> R) (p q : nat -> bool) l,
  (forall n, 0 <= h n) -> (forall n, p n = true -> q n = true) ->
  sumR (map h (filter p l)) <= sumR (map h (filter q l)).
Proof.
  intros h p q l Hh Hpq; induction l as [|x t IH]; simpl; [lra|].
  destruct (p x) eqn:Ep; [rewrite (Hpq x Ep); simpl; lra|].
  destruct (q x); simpl; [assert (G := Hh x); lra | lra].
Qed.

Lemma sum_f_R0_seq : forall (h : nat -> R) K, sum_f_R0 h K = sumR (map h (seq 0 (S K))).
Proof.
  assert (G : forall l a, sumR (l ++ [a]) = sumR l + a).
  { induction l as [|y t IHt]; intros a; simpl; [lra | rewrite IHt; lra]. }
  intros h K; induction K as [|K IH]; [simpl; lra|].
  change (sum_f_R0 h (S K)) with (sum_f_R0 h K + h (S K)).
  rewrite IH, (seq_S (S K)), map_app; cbn [map]; rewrite G; simpl; lra.
Qed.

Lemma filter_all : forall (p : nat -> bool) l, (forall x, In x l -> p x = true) -> filter p l = l.
Proof.
  intros p l; induction l as [|x t IH]; intros H; simpl; [reflexivity|].
  rewrite (H x (or_introl eq_refl)), IH; [reflexivity | intros y Hy; apply H; right; exact Hy].
Qed.

Lemma filter_none : forall (p : nat -> bool) l, (forall x, In x l -> p x = false) -> filter p l = [].
Proof.
  intros p l; induction l as [|x t IH]; intros H; simpl; [reflexivity|].
  rewrite (H x (or_introl eq_refl)); apply IH; intros y Hy; apply H; right; exact Hy.
Qed.

Lemma filter_le_seq : forall N K, (N <= K)%nat ->
  filter (fun n => Nat.leb n N) (seq 0 (S K)) = seq 0 (S N).
Proof.
  intros N K HNK.
  replace (S K) with (S N + (K - N))%nat by lia.
  rewrite seq_app, filter_app.
  rewrite filter_all by (intros x Hx; apply in_seq in Hx; apply Nat.leb_le; lia).
  rewrite filter_none by (intros x Hx; apply in_seq in Hx; apply Nat.leb_gt; lia).
  apply app_nil_r.
Qed.

Theorem countable_antisymmetric_sum_zero : forall l,
  infinite_sum (fun n => Rabs (g n)) l -> infinite_sum g 0.
Proof.
  intros la Hconv eps Heps.
  destruct (Hconv (eps / 2)) as [N HN]; [lra|].
  (* every index of 0..N and its image lie below M *)
  set (M := fold_right Nat.max N (map sigma (seq 0 (S N)))).
  assert (HM : forall i, (i <= N)%nat -> (i <= M)%nat /\ (sigma i <= M)%nat).
  { intros i Hi; unfold M; split.
    - clear -Hi; induction (map sigma (seq 0 (S N))) as [|a t IH]; simpl; lia.
    - assert (Hin : In (sigma i) (map sigma (seq 0 (S N)))) by (apply in_map, in_seq; lia).
      clear -Hin; induction (map sigma (seq 0 (S N))) as [|a t IH]; simpl in *; [contradiction|].
      destruct Hin as [E|Hin]; [subst; lia | specialize (IH Hin); lia]. }
  exists M; intros K HK; unfold R_dist; rewrite Rminus_0_r.
  set (p := fun n => orb (Nat.leb n N) (Nat.leb (sigma n) N)).
  set (L := seq 0 (S K)).
  rewrite sum_f_R0_seq; fold L.
  rewrite (sumR_filter p g L).
  assert (Z : sumR (map g (filter p L)) = 0).
  { apply closed_sum_zero; [apply NoDup_filter, seq_NoDup|].
    intros n Hn; apply filter_In in Hn; destruct Hn as [Hn Hp]; apply filter_In; split.
    - unfold L in *; apply in_seq in Hn; apply in_seq; unfold p in Hp.
      apply orb_true_iff in Hp; destruct Hp as [Hp|Hp]; apply Nat.leb_le in Hp.
      + destruct (HM n Hp); lia.
      + assert (G := HM N (le_n N)); lia.
    - unfold p in *; rewrite sigma_inv; apply orb_true_iff in Hp; apply orb_true_iff; tauto. }
  rewrite Z, Rplus_0_l.
  apply (Rle_lt_trans _ _ _ (sumR_abs g _)).
  (* the rest has indices above N: bounded by the tail of |g| *)
  assert (Hle : sumR (map (fun n => Rabs (g n)) (filter (fun n => negb (p n)) L)) <=
                sumR (map (fun n => Rabs (g n)) (filter (fun n => negb (Nat.leb n N)) L))).
  { apply sumR_nonneg_filter_le; [intros; apply Rabs_pos|].
    intros n Hn; unfold p in Hn; rewrite negb_orb in Hn; apply andb_true_iff in Hn; tauto. }
  assert (HNK : (N <= K)%nat) by (assert (G := HM N (le_n N)); lia).
  assert (Split := sumR_filter (fun n => Nat.leb n N) (fun n => Rabs (g n)) L).
  unfold L in Split; rewrite filter_le_seq in Split by exact HNK.
  rewrite <- !sum_f_R0_seq in Split.
  assert (H1 := HN K HNK); assert (H2 := HN N (le_n N)); unfold R_dist in H1, H2.
  apply Rabs_def2 in H1; apply Rabs_def2 in H2.
  unfold L in *; destruct H1, H2; lra.
Qed.

End Countable.

(** Theorem 1, countable form. *)
Theorem theorem1_countable :
  forall (A X : Type) (choice : A -> A -> X) (s : nat -> A * A) (sigma : nat -> nat)
         (w f : A -> A -> R) (l : R),
  (forall m n, s m = s n -> m = n) ->
  (forall n, s (sigma n) = swap A (s n)) ->
  (forall x y, w x y = w y x) ->
  (forall x y, choice x y = choice y x -> f x y = - f y x) ->
  (forall n, choice (fst (s n)) (snd (s n)) = choice (snd (s n)) (fst (s n))) ->
  infinite_sum (fun n => Rabs (w (fst (s n)) (snd (s n)) * f (fst (s n)) (snd (s n)))) l ->
  infinite_sum (fun n => w (fst (s n)) (snd (s n)) * f (fst (s n)) (snd (s n))) 0.
Proof.
  intros A X choice s sigma w f l Hinj Hsw Hw Hf Hsh Habs.
  set (g := fun n => w (fst (s n)) (snd (s n)) * f (fst (s n)) (snd (s n))).
  assert (Hinv : forall n, sigma (sigma n) = n).
  { intros n; apply Hinj; rewrite !Hsw; unfold swap; destruct (s n); reflexivity. }
  assert (Hanti : forall n, g (sigma n) = - g n).
  { intros n; unfold g; rewrite Hsw; unfold swap; simpl.
    rewrite (Hw (snd (s n)) (fst (s n))), (Hf (snd (s n)) (fst (s n))); [lra|].
    symmetry; apply Hsh. }
  exact (countable_antisymmetric_sum_zero g sigma Hinv Hanti l Habs).
Qed.
