(** * Tie classes exactly as SPEC 2.2 builds them, and the facts C9 and C7 need.

    The values of C_R ∪ C_H (rationals, each brought to its reduced form [Qred]) are sorted
    in decreasing order; walking the sorted list, a gap larger than [tol] between neighbours
    starts a new class.  Class [0] is the highest (as in the package's [tie_classes]).  The
    comparison the classifier uses is [ge_tie]: "x's class is at least y's".

    Proved here: the classes do not depend on the order of the values (so a tuple and its
    swap share them, [ge_tie_swap]); a higher value never has a lower class ([tie_class_mono]);
    with [tol = 0] a strictly higher value has a strictly higher class ([tie_class_strict_0]);
    hence C9 for the construction ([c9_spec_tie_classes]) and C7 with value-strictly-worst
    choices at [tol = 0] ([c7_spec_tol0]). *)

From Coq Require Import List Bool QArith Qreduction Lia Permutation Sorting.Sorted
  Sorting.Mergesort Orders Lqa.
From CsmisspecProofs Require Import Classification.
Import ListNotations.

Module QDesc <: TotalLeBool.
  Definition t := Q.
  Definition leb (x y : Q) : bool := Qle_bool y x.
  Theorem leb_total : forall x y, leb x y = true \/ leb y x = true.
  Proof.
    intros x y; unfold leb; rewrite !Qle_bool_iff.
    destruct (Qlt_le_dec x y) as [H|H]; [right; apply Qlt_le_weak; exact H | left; exact H].
  Qed.
End QDesc.

Module QSort := Sort QDesc.

(** "a - b > tol": the gap between neighbours a >= b starts a new class. *)
Definition gap (tol a b : Q) : bool := negb (Qle_bool (a - b) tol).

Fixpoint walk (tol prev : Q) (k : nat) (l : list Q) : list (Q * nat) :=
  match l with
  | [] => []
  | x :: t => let k' := if gap tol prev x then S k else k in (x, k') :: walk tol x k' t
  end.

(** Each value of the sorted list with its class. *)
Definition levels (tol : Q) (vals : list Q) : list (Q * nat) :=
  match QSort.sort (map Qred vals) with
  | [] => []
  | x :: t => (x, O) :: walk tol x O t
  end.

(** The class of the value [q] in the list [L] of [levels] (the first entry equal to it). *)
Definition class_of (L : list (Q * nat)) (q : Q) : nat :=
  match find (fun p => Qeq_bool (fst p) q) L with
  | Some p => snd p
  | None => O
  end.

Definition tie_class (tol : Q) (vals : list Q) (q : Q) : nat := class_of (levels tol vals) q.

(** The comparison of SPEC 2.2 for the tuple <C_R, C_H>: classes over the union's values
    (computed once per tuple: [ge_tie v tol R H] is a closure over the levels). *)
Definition ge_tie {X : Type} (v : X -> Q) (tol : Q) (R H : list X) : X -> X -> bool :=
  let L := levels tol (map v (R ++ H)) in fun x y => Nat.leb (class_of L (v x)) (class_of L (v y)).

Lemma ge_tie_eq : forall (X : Type) (v : X -> Q) tol R H x y,
  ge_tie v tol R H x y =
  Nat.leb (tie_class tol (map v (R ++ H)) (v x)) (tie_class tol (map v (R ++ H)) (v y)).
Proof. reflexivity. Qed.

Lemma ge_tie_trans : forall (X : Type) (v : X -> Q) tol R H x y z,
  ge_tie v tol R H x y = true -> ge_tie v tol R H y z = true -> ge_tie v tol R H x z = true.
Proof. intros; rewrite ge_tie_eq in *; rewrite Nat.leb_le in *; lia. Qed.

Lemma ge_tie_total : forall (X : Type) (v : X -> Q) tol R H x y,
  ge_tie v tol R H x y = true \/ ge_tie v tol R H y x = true.
Proof. intros; rewrite !ge_tie_eq, !Nat.leb_le; lia. Qed.

(** ** The classes do not depend on the order of the values. *)
Definition desc (a b : Q) : Prop := QDesc.leb a b = true.

Lemma desc_trans : forall a b c, desc a b -> desc b c -> desc a c.
Proof.
  unfold desc, QDesc.leb; intros a b c; rewrite !Qle_bool_iff; intros H1 H2.
  apply (Qle_trans _ b); assumption.
Qed.

Lemma sorted_perm_unique : forall l1 l2,
  StronglySorted desc l1 -> StronglySorted desc l2 -> Permutation l1 l2 ->
  (forall x, In x l1 -> Qred x = x) -> (forall x, In x l2 -> Qred x = x) -> l1 = l2.
Proof.
  induction l1 as [|a t1 IH]; intros l2 S1 S2 P R1 R2.
  - symmetry; apply Permutation_nil; exact P.
  - destruct l2 as [|b t2]; [apply Permutation_sym, Permutation_nil in P; discriminate|].
    apply StronglySorted_inv in S1; destruct S1 as [S1 F1].
    apply StronglySorted_inv in S2; destruct S2 as [S2 F2].
    rewrite Forall_forall in F1, F2.
    assert (Hab : a = b).
    { assert (Ha : In a (b :: t2)) by (apply (Permutation_in a P); left; reflexivity).
      assert (Hb : In b (a :: t1)) by (apply (Permutation_in b (Permutation_sym P)); left; reflexivity).
      assert (L1 : b <= a).
      { destruct Hb as [E|Hb]; [rewrite E; apply Qle_refl|].
        apply Qle_bool_iff, (F1 b Hb). }
      assert (L2 : a <= b).
      { destruct Ha as [E|Ha]; [rewrite E; apply Qle_refl|].
        apply Qle_bool_iff, (F2 a Ha). }
      rewrite <- (R1 a (or_introl eq_refl)), <- (R2 b (or_introl eq_refl)).
      apply Qred_complete, Qle_antisym; assumption. }
    subst b; f_equal; apply IH; [exact S1 | exact S2 | apply Permutation_cons_inv in P; exact P
      | intros x Hx; apply R1; right; exact Hx | intros x Hx; apply R2; right; exact Hx].
Qed.

Lemma sort_reduced : forall vals x, In x (QSort.sort (map Qred vals)) -> Qred x = x.
Proof.
  intros vals x Hx.
  apply (Permutation_in x (Permutation_sym (QSort.Permuted_sort (map Qred vals)))) in Hx.
  apply in_map_iff in Hx; destruct Hx as [y [E _]]; subst x.
  apply Qred_complete, Qred_correct.
Qed.

Lemma sort_strongly_sorted : forall l, StronglySorted desc (QSort.sort l).
Proof.
  intros l; apply Sorted_StronglySorted; [intros a b c; apply desc_trans|].
  apply Sorted_LocallySorted_iff; apply QSort.LocallySorted_sort.
Qed.

Lemma sort_perm : forall vals1 vals2, Permutation vals1 vals2 ->
  QSort.sort (map Qred vals1) = QSort.sort (map Qred vals2).
Proof.
  intros vals1 vals2 P; apply sorted_perm_unique;
    [apply sort_strongly_sorted | apply sort_strongly_sorted | | apply sort_reduced | apply sort_reduced].
  apply (Permutation_trans (Permutation_sym (QSort.Permuted_sort _))).
  apply (Permutation_trans (Permutation_map Qred P)), QSort.Permuted_sort.
Qed.

Theorem tie_class_perm : forall tol vals1 vals2 q, Permutation vals1 vals2 ->
  tie_class tol vals1 q = tie_class tol vals2 q.
Proof. intros tol v1 v2 q P; unfold tie_class, levels; rewrite (sort_perm v1 v2 P); reflexivity. Qed.

Theorem ge_tie_swap : forall (X : Type) (v : X -> Q) tol R H x y,
  ge_tie v tol R H x y = ge_tie v tol H R x y.
Proof.
  intros; rewrite !ge_tie_eq.
  assert (P : Permutation (map v (R ++ H)) (map v (H ++ R)))
    by (apply Permutation_map, Permutation_app_comm).
  rewrite !(tie_class_perm tol _ _ _ P); reflexivity.
Qed.

(** ** Classes are monotone in the value; strictly so at tol = 0. *)
Definition rel (p p' : Q * nat) : Prop := fst p' <= fst p /\ (snd p <= snd p')%nat.
Definition rel_s (p p' : Q * nat) : Prop := rel p p' /\ (fst p' < fst p -> (snd p < snd p')%nat).

Lemma gap0_iff : forall a b, gap 0 a b = true <-> b < a.
Proof.
  intros a b; unfold gap; rewrite negb_true_iff; split; intros H.
  - destruct (Qlt_le_dec b a) as [L|L]; [exact L|].
    assert (Qle_bool (a - b) 0 = true) by (apply Qle_bool_iff; lra); congruence.
  - destruct (Qle_bool (a - b) 0) eqn:E; [|reflexivity].
    apply Qle_bool_iff in E; lra.
Qed.

Lemma walk_fst : forall tol l prev k, map fst (walk tol prev k l) = l.
Proof. induction l as [|x t IH]; intros; simpl; [reflexivity | rewrite IH; reflexivity]. Qed.

Lemma walk_sorted : forall tol l prev k,
  StronglySorted desc l -> (forall x, In x l -> x <= prev) ->
  StronglySorted rel (walk tol prev k l) /\
  Forall (fun p => fst p <= prev /\ (k <= snd p)%nat) (walk tol prev k l).
Proof.
  intros tol; induction l as [|x t IH]; intros prev k Ss B; simpl; [split; constructor|].
  apply StronglySorted_inv in Ss; destruct Ss as [Ss F]; rewrite Forall_forall in F.
  set (k' := if gap tol prev x then S k else k).
  assert (Hk : (k <= k')%nat) by (unfold k'; destruct (gap tol prev x); lia).
  assert (Hx : x <= prev) by (apply B; left; reflexivity).
  destruct (IH x k' Ss (fun y Hy => proj1 (Qle_bool_iff _ _) (F y Hy))) as [S' F'].
  rewrite Forall_forall in F'.
  split.
  - constructor; [exact S'|]; apply Forall_forall; intros p Hp; destruct (F' p Hp); split; simpl; assumption.
  - constructor; [split; simpl; assumption|]; apply Forall_forall; intros p Hp.
    destruct (F' p Hp); split; [apply (Qle_trans _ x); assumption | lia].
Qed.

Lemma walk_strict : forall l prev k,
  StronglySorted desc l -> (forall x, In x l -> x <= prev) ->
  StronglySorted rel_s (walk 0 prev k l) /\
  Forall (fun p => fst p <= prev /\ (k <= snd p)%nat /\ (fst p < prev -> (k < snd p)%nat))
    (walk 0 prev k l).
Proof.
  induction l as [|x t IH]; intros prev k Ss B; simpl; [split; constructor|].
  apply StronglySorted_inv in Ss; destruct Ss as [Ss F]; rewrite Forall_forall in F.
  set (k' := if gap 0 prev x then S k else k).
  assert (Hx : x <= prev) by (apply B; left; reflexivity).
  assert (Hk : (k <= k')%nat) by (unfold k'; destruct (gap 0 prev x); lia).
  assert (Hks : x < prev -> (k < k')%nat).
  { intros L; unfold k'; rewrite (proj2 (gap0_iff prev x) L); lia. }
  destruct (IH x k' Ss (fun y Hy => proj1 (Qle_bool_iff _ _) (F y Hy))) as [S' F'].
  rewrite Forall_forall in F'.
  split.
  - constructor; [exact S'|]; apply Forall_forall; intros p Hp.
    destruct (F' p Hp) as [A [C D]]; split; [split; simpl; assumption | simpl; exact D].
  - constructor; [split; [exact Hx | split; [exact Hk | exact Hks]]|].
    apply Forall_forall; intros p Hp; destruct (F' p Hp) as [A [C D]].
    split; [apply (Qle_trans _ x); assumption|]; split; [lia|]; intros L.
    destruct (Qlt_le_dec x prev) as [Lx|Lx]; [assert (G := Hks Lx); lia|].
    assert (G : (k' < snd p)%nat) by (apply D; lra); lia.
Qed.

Lemma levels_sorted : forall tol vals, StronglySorted rel (levels tol vals).
Proof.
  intros tol vals; unfold levels.
  assert (S := sort_strongly_sorted (map Qred vals)).
  destruct (QSort.sort (map Qred vals)) as [|x t]; [constructor|].
  apply StronglySorted_inv in S; destruct S as [S F]; rewrite Forall_forall in F.
  destruct (walk_sorted tol t x O S (fun y Hy => proj1 (Qle_bool_iff _ _) (F y Hy))) as [S' F'].
  constructor; [exact S'|]; rewrite Forall_forall in *; intros p Hp; destruct (F' p Hp).
  split; simpl; [assumption | lia].
Qed.

Lemma levels_strict : forall vals, StronglySorted rel_s (levels 0 vals).
Proof.
  intros vals; unfold levels.
  assert (S := sort_strongly_sorted (map Qred vals)).
  destruct (QSort.sort (map Qred vals)) as [|x t]; [constructor|].
  apply StronglySorted_inv in S; destruct S as [S F]; rewrite Forall_forall in F.
  destruct (walk_strict t x O S (fun y Hy => proj1 (Qle_bool_iff _ _) (F y Hy))) as [S' F'].
  constructor; [exact S'|]; rewrite Forall_forall in *; intros p Hp; destruct (F' p Hp) as [A [C D]].
  split; [split; simpl; [assumption | lia] | simpl; exact D].
Qed.

Lemma levels_fst : forall tol vals, map fst (levels tol vals) = QSort.sort (map Qred vals).
Proof.
  intros; unfold levels; destruct (QSort.sort (map Qred vals)); simpl; [reflexivity|].
  rewrite walk_fst; reflexivity.
Qed.

Lemma levels_find : forall tol vals q, In q vals ->
  exists p, find (fun p => Qeq_bool (fst p) q) (levels tol vals) = Some p.
Proof.
  intros tol vals q Hq.
  assert (Hin : In (Qred q) (map fst (levels tol vals))).
  { rewrite levels_fst; apply (Permutation_in _ (QSort.Permuted_sort _)), in_map, Hq. }
  apply in_map_iff in Hin; destruct Hin as [p0 [E Hp0]].
  destruct (find (fun p => Qeq_bool (fst p) q) (levels tol vals)) eqn:Hf; [eexists; reflexivity|].
  assert (G := find_none _ _ Hf p0 Hp0); simpl in G; rewrite E in G.
  assert (Qeq_bool (Qred q) q = true) by (apply Qeq_bool_iff, Qred_correct); congruence.
Qed.

Lemma find_mono : forall L q1 q2 p1 p2, StronglySorted rel L ->
  find (fun p => Qeq_bool (fst p) q1) L = Some p1 ->
  find (fun p => Qeq_bool (fst p) q2) L = Some p2 -> q2 <= q1 -> (snd p1 <= snd p2)%nat.
Proof.
  induction L as [|p t IH]; intros q1 q2 p1 p2 S H1 H2 L; [discriminate|].
  apply StronglySorted_inv in S; destruct S as [S F]; rewrite Forall_forall in F.
  simpl in H1, H2.
  destruct (Qeq_bool (fst p) q1) eqn:E1; destruct (Qeq_bool (fst p) q2) eqn:E2.
  - inversion H1; inversion H2; subst; lia.
  - inversion H1; subst p1; apply find_some in H2; destruct H2 as [Hp2 _].
    apply (F p2 Hp2).
  - apply find_some in H1; destruct H1 as [Hp1 Q1]; apply Qeq_bool_iff in Q1.
    apply Qeq_bool_iff in E2; destruct (F p1 Hp1) as [A _].
    assert (Qeq_bool (fst p) q1 = true) by (apply Qeq_bool_iff; lra); congruence.
  - apply (IH q1 q2 p1 p2 S H1 H2 L).
Qed.

Lemma find_strict : forall L q1 q2 p1 p2, StronglySorted rel_s L ->
  find (fun p => Qeq_bool (fst p) q1) L = Some p1 ->
  find (fun p => Qeq_bool (fst p) q2) L = Some p2 -> q2 < q1 -> (snd p1 < snd p2)%nat.
Proof.
  induction L as [|p t IH]; intros q1 q2 p1 p2 S H1 H2 L; [discriminate|].
  apply StronglySorted_inv in S; destruct S as [S F]; rewrite Forall_forall in F.
  simpl in H1, H2.
  destruct (Qeq_bool (fst p) q1) eqn:E1; destruct (Qeq_bool (fst p) q2) eqn:E2.
  - apply Qeq_bool_iff in E1; apply Qeq_bool_iff in E2; lra.
  - inversion H1; subst p1; apply find_some in H2; destruct H2 as [Hp2 Q2].
    apply Qeq_bool_iff in Q2; apply Qeq_bool_iff in E1.
    destruct (F p2 Hp2) as [_ D]; apply D; lra.
  - apply find_some in H1; destruct H1 as [Hp1 Q1]; apply Qeq_bool_iff in Q1.
    apply Qeq_bool_iff in E2; destruct (F p1 Hp1) as [[A _] _]; lra.
  - apply (IH q1 q2 p1 p2 S H1 H2 L).
Qed.

Theorem tie_class_mono : forall tol vals a b, In a vals -> In b vals -> b <= a ->
  (tie_class tol vals a <= tie_class tol vals b)%nat.
Proof.
  intros tol vals a b Ha Hb L; unfold tie_class, class_of.
  destruct (levels_find tol vals a Ha) as [pa Ea]; destruct (levels_find tol vals b Hb) as [pb Eb].
  rewrite Ea, Eb; apply (find_mono _ a b pa pb (levels_sorted tol vals) Ea Eb L).
Qed.

Theorem tie_class_strict_0 : forall vals a b, In a vals -> In b vals -> b < a ->
  (tie_class 0 vals a < tie_class 0 vals b)%nat.
Proof.
  intros vals a b Ha Hb L; unfold tie_class, class_of.
  destruct (levels_find 0 vals a Ha) as [pa Ea]; destruct (levels_find 0 vals b Hb) as [pb Eb].
  rewrite Ea, Eb; apply (find_strict _ a b pa pb (levels_strict vals) Ea Eb L).
Qed.

(** ** The classifier with these classes: C9 and C7. *)
Lemma find_ext : forall (X : Type) (p q : X -> bool) l,
  (forall x, p x = q x) -> find p l = find q l.
Proof.
  intros X p q l E; induction l as [|x t IH]; simpl; [reflexivity|].
  rewrite E; destruct (q x); [reflexivity | exact IH].
Qed.

Lemma is_max_ext : forall (X : Type) (ge1 ge2 : X -> X -> bool) x l,
  (forall a b, ge1 a b = ge2 a b) -> is_max X ge1 x l = is_max X ge2 x l.
Proof.
  intros X ge1 ge2 x l E; induction l as [|y t IH]; simpl; [reflexivity|].
  unfold is_max in *; simpl; rewrite E, IH; reflexivity.
Qed.

Lemma hchoice_ext : forall (X : Type) eq_dec (ge1 ge2 : X -> X -> bool) R H,
  (forall a b, ge1 a b = ge2 a b) -> hchoice X eq_dec ge1 R H = hchoice X eq_dec ge2 R H.
Proof.
  intros X eq_dec ge1 ge2 R H E; unfold hchoice.
  rewrite (find_ext X _ (fun x => is_max X ge2 x H && inb X eq_dec x R) H)
    by (intros x; rewrite (is_max_ext X ge1 ge2 x H E); reflexivity).
  rewrite (find_ext X (fun x => is_max X ge1 x H) (fun x => is_max X ge2 x H) H)
    by (intros x; apply is_max_ext, E).
  reflexivity.
Qed.

(** C9 for the SPEC 2.2 construction: each orientation computes its own classes over its own
    union, for any tolerance; both orientations non-DETECTABLE => the same choice. *)
Theorem c9_spec_tie_classes : forall (X : Type) (eq_dec : forall x y : X, {x = y} + {x <> y})
  (v : X -> Q) (tol : Q) (lt : X -> X -> Prop),
  (forall x, ~ lt x x) -> (forall x y z, lt x y -> lt y z -> lt x z) ->
  forall Cx Cy a b,
  StronglySorted lt Cx -> StronglySorted lt Cy ->
  hchoice X eq_dec (ge_tie v tol Cy Cx) Cy Cx = Some a ->
  hchoice X eq_dec (ge_tie v tol Cx Cy) Cx Cy = Some b ->
  In a Cy -> In b Cx -> a = b.
Proof.
  intros X eq_dec v tol lt Hirr Htr Cx Cy a b Sx Sy Ha Hb HaY HbX.
  rewrite (hchoice_ext X eq_dec _ (ge_tie v tol Cx Cy)) in Ha
    by (intros; apply ge_tie_swap).
  exact (c9_shared_choice X eq_dec (ge_tie v tol Cx Cy) (ge_tie_trans X v tol Cx Cy)
           lt Hirr Htr Cx Cy a b Sx Sy Ha Hb HaY HbX).
Qed.

Lemma strict_value_strict_class : forall (X : Type) (v : X -> Q) R H c r,
  In c (R ++ H) -> In r (R ++ H) -> v c < v r -> ge_tie v 0 R H c r = false.
Proof.
  intros X v R H c r Hc Hr L; rewrite ge_tie_eq; apply Nat.leb_gt.
  apply tie_class_strict_0; [apply in_map, Hr | apply in_map, Hc | exact L].
Qed.

(** C7 (|C_H| >= 2) at tol = 0 with the human's choice strictly worst in C_R by value. *)
Theorem c7_spec_tol0 : forall (X : Type) (eq_dec : forall x y : X, {x = y} + {x <> y})
  (v : X -> Q) R H c,
  hchoice X eq_dec (ge_tie v 0 R H) R H = Some c -> In c R ->
  (exists r, In r R /\ r <> c) ->
  (forall r, In r R -> r <> c -> v c < v r) ->
  (exists h, In h H /\ h <> c) ->
  classify X eq_dec (ge_tie v 0 R H) R H c = B D3.
Proof.
  intros X eq_dec v R H c Hc HcR Hr Hw Hh.
  apply (c7_optimal_human X eq_dec _ (ge_tie_trans X v 0 R H) (ge_tie_total X v 0 R H));
    try assumption.
  intros r HrR Hrc; apply strict_value_strict_class;
    [apply in_or_app; left; exact HcR | apply in_or_app; left; exact HrR | apply Hw; assumption].
Qed.

(** C7 with |C_H| = 1 at tol = 0: C_H = [c], c strictly worst in C_R by value => B2. *)
Theorem c7_singleton_spec_tol0 : forall (X : Type) (eq_dec : forall x y : X, {x = y} + {x <> y})
  (v : X -> Q) R c,
  In c R -> (exists r, In r R /\ r <> c) -> (forall r, In r R -> r <> c -> v c < v r) ->
  hchoice X eq_dec (ge_tie v 0 R [c]) R [c] = Some c /\
  classify X eq_dec (ge_tie v 0 R [c]) R [c] c = B D2.
Proof.
  intros X eq_dec v R c HcR Hr Hw.
  apply (c7_singleton_is_B2 X eq_dec _ (ge_tie_trans X v 0 R [c]) (ge_tie_total X v 0 R [c]));
    try assumption.
  intros r HrR Hrc; apply strict_value_strict_class;
    [apply in_or_app; left; exact HcR | apply in_or_app; left; exact HrR | apply Hw; assumption].
Qed.
