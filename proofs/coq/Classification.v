(** * The classification of SPEC 2.2, B1 empty, totality, C9 and C7, for every finite size.

    Choices: a type [X] with decidable equality.  Choice sets: lists of choices.
    Rewards enter only through the tie-class comparison [ge x y] ("x's tie class is at least
    y's"), a boolean relation assumed transitive and total, fixed once per tuple
    <C_R, C_H> (it is computed over the union C_R ++ C_H, so the tuple and its swap share it).
    Two instances are given at the end: exact ties on Q ([tol = 0]) and any tie-class index
    over the union (the SPEC 2.2 revised rule with [tol >= 0]).  "x maximises v over C" is
    [is_max x C]: x's class is at least that of every element of C, i.e. x is in the highest
    class present in C. *)

From Coq Require Import List Bool QArith Lia Sorting.Sorted.
Import ListNotations.

Section Classify.

Variable X : Type.
Variable eq_dec : forall x y : X, {x = y} + {x <> y}.
Variable ge : X -> X -> bool.
Hypothesis ge_trans : forall x y z, ge x y = true -> ge y z = true -> ge x z = true.
Hypothesis ge_total : forall x y, ge x y = true \/ ge y x = true.

Lemma ge_refl : forall x, ge x x = true.
Proof. intros x; destruct (ge_total x x); assumption. Qed.

Definition inb (x : X) (l : list X) : bool :=
  existsb (fun y => if eq_dec x y then true else false) l.

Lemma inb_iff : forall x l, inb x l = true <-> In x l.
Proof.
  intros x l; unfold inb; rewrite existsb_exists; split.
  - intros [y [Hy Heq]]; destruct (eq_dec x y); [subst; exact Hy | discriminate].
  - intros H; exists x; split; [exact H | destruct (eq_dec x x); [reflexivity | contradiction]].
Qed.

Lemma inb_false : forall x l, inb x l = false <-> ~ In x l.
Proof.
  intros x l; rewrite <- inb_iff; destruct (inb x l); split; congruence.
Qed.

Definition subsetb (a b : list X) : bool := forallb (fun x => inb x b) a.

Lemma subsetb_iff : forall a b, subsetb a b = true <-> (forall x, In x a -> In x b).
Proof.
  intros a b; unfold subsetb; rewrite forallb_forall; split; intros H x Hx;
  [apply inb_iff | rewrite inb_iff]; apply H; exact Hx.
Qed.

Definition is_max (x : X) (l : list X) : bool := forallb (fun y => ge x y) l.

Lemma is_max_iff : forall x l, is_max x l = true <-> (forall y, In y l -> ge x y = true).
Proof. intros; unfold is_max; apply forallb_forall. Qed.

(** "x attains v*": x is in the highest class of the union. *)
Definition attains (R H : list X) (x : X) : bool := is_max x (R ++ H).

Inductive relation := EQUAL | SUBSET | SUPERSET | INTERSECTING | DISJOINT.
Inductive location := BOTH | ROBOT_ONLY | HUMAN_ONLY.
Inductive digit := D1 | D2 | D3.
Inductive code := DETECTABLE | EXACT | A (d : digit) | B (d : digit) | UNCLASSIFIED
                | INVALID (* assembled for DISJOINT: shown below never to be returned *).

Definition rel (R H : list X) : relation :=
  match subsetb R H, subsetb H R with
  | true, true => EQUAL
  | true, false => SUBSET
  | false, true => SUPERSET
  | false, false => if existsb (fun x => inb x H) R then INTERSECTING else DISJOINT
  end.

Definition loc (R H : list X) : location :=
  if existsb (fun x => attains R H x && inb x H) R then BOTH
  else if existsb (fun x => attains R H x && negb (inb x H)) R then ROBOT_ONLY
  else HUMAN_ONLY.

(** The code, assembled mechanically (letter + digit), so that a B1 *could* be produced. *)
Definition classify (R H : list X) (c : X) : code :=
  if negb (inb c R) then DETECTABLE else
  let letter := match loc R H with
                | BOTH => A | ROBOT_ONLY => B | HUMAN_ONLY => fun _ => UNCLASSIFIED end in
  match rel R H with
  | EQUAL => EXACT
  | SUBSET => letter D1
  | SUPERSET => letter D2
  | INTERSECTING => letter D3
  | DISJOINT => INVALID
  end.

(** The optimal human: a maximiser over C_H, preferring one also in C_R, then the first in
    C_H's order. [None] only for an empty C_H. *)
Definition hchoice (R H : list X) : option X :=
  match find (fun x => is_max x H && inb x R) H with
  | Some c => Some c
  | None => find (fun x => is_max x H) H
  end.

(** ** B1 is empty: for every tuple and every choice (explicit or optimal). *)
Theorem b1_empty : forall R H c, classify R H c <> B D1.
Proof.
  intros R H c; unfold classify.
  destruct (negb (inb c R)); [discriminate|].
  unfold rel; destruct (subsetb R H) eqn:Hs, (subsetb H R);
  try destruct (existsb (fun x => inb x H) R);
  destruct (loc R H) eqn:Hl; simpl; try discriminate.
  (* SUBSET with ROBOT_ONLY: some x in R \ H, but R is a subset of H *)
  all: unfold loc in Hl;
    destruct (existsb (fun x => attains R H x && inb x H) R); [discriminate|];
    destruct (existsb (fun x => attains R H x && negb (inb x H)) R) eqn:Hro; [|discriminate];
    apply existsb_exists in Hro; destruct Hro as [x [Hx Hb]];
    apply andb_true_iff in Hb; destruct Hb as [_ Hn];
    apply negb_true_iff, inb_false in Hn;
    exfalso; apply Hn, (proj1 (subsetb_iff R H) Hs), Hx.
Qed.

(** ** Totality on non-DETECTABLE tuples: with c_H in C_H, the code is one of exactly
    A1, A2, A3, B2, B3, EXACT, UNCLASSIFIED. *)
Theorem classify_total : forall R H c,
  In c H -> classify R H c <> DETECTABLE ->
  In (classify R H c) [A D1; A D2; A D3; B D2; B D3; EXACT; UNCLASSIFIED].
Proof.
  intros R H c HcH Hnd.
  assert (HB1 := b1_empty R H c).
  unfold classify in *.
  destruct (inb c R) eqn:HcR; simpl in *; [| contradiction].
  destruct (rel R H) eqn:Hrel; destruct (loc R H); simpl; try (auto 10; fail).
  all: exfalso; first [apply HB1; reflexivity | idtac].
  (* DISJOINT is impossible: c is in both sets *)
  all: unfold rel in Hrel; destruct (subsetb R H), (subsetb H R); try discriminate;
    assert (Hex : existsb (fun x => inb x H) R = true) by
      (apply existsb_exists; exists c; split; [apply inb_iff; exact HcR | apply inb_iff; exact HcH]);
    rewrite Hex in Hrel; discriminate.
Qed.

(** ** The optimal human's choice is a maximiser over C_H; if some maximiser lies in C_R, the
    choice is the first such one. *)
Lemma hchoice_spec : forall R H c,
  hchoice R H = Some c -> In c H /\ is_max c H = true.
Proof.
  intros R H c; unfold hchoice.
  destruct (find (fun x => is_max x H && inb x R) H) eqn:Hf.
  - intros E; inversion E; subst.
    apply find_some in Hf; destruct Hf as [Hin Hp]; apply andb_true_iff in Hp; tauto.
  - intros Hf2; apply find_some in Hf2; exact Hf2.
Qed.

Lemma hchoice_in_robot : forall R H c,
  hchoice R H = Some c -> In c R ->
  find (fun x => is_max x H && inb x R) H = Some c.
Proof.
  intros R H c; unfold hchoice.
  destruct (find (fun x => is_max x H && inb x R) H) eqn:Hf; [intros E _; exact E|].
  intros Hf2 HcR; apply find_some in Hf2; destruct Hf2 as [HcH Hmax].
  exfalso; assert (Hno := find_none _ _ Hf c HcH); simpl in Hno.
  rewrite Hmax in Hno; simpl in Hno; apply inb_false in Hno; contradiction.
Qed.

Lemma hchoice_some : forall R H, H <> [] -> exists c, hchoice R H = Some c.
Proof.
  intros R H Hne.
  (* a maximiser of a non-empty list exists *)
  assert (Hmax : forall l, l <> [] -> exists m, In m l /\ forall y, In y l -> ge m y = true).
  { induction l as [|x t IH]; intros Hl; [contradiction|].
    destruct t as [|x' t'].
    - exists x; split; [left; reflexivity|]; intros y [Hy|[]]; subst; apply ge_refl.
    - destruct IH as [m [Hm Hall]]; [discriminate|].
      destruct (ge x m) eqn:Hxm.
      + exists x; split; [left; reflexivity|]; intros y [Hy|Hy]; [subst; apply ge_refl|].
        apply (ge_trans x m y); [exact Hxm | apply Hall; exact Hy].
      + exists m; split; [right; exact Hm|]; intros y [Hy|Hy]; [subst|apply Hall; exact Hy].
        destruct (ge_total m y); [assumption | congruence]. }
  destruct (Hmax H Hne) as [m [HmH Hm]].
  unfold hchoice; destruct (find (fun x => is_max x H && inb x R) H); [eexists; reflexivity|].
  destruct (find (fun x => is_max x H) H) eqn:Hf; [eexists; reflexivity|].
  exfalso; assert (Hno := find_none _ _ Hf m HmH); simpl in Hno.
  assert (is_max m H = true) by (apply is_max_iff; exact Hm); congruence.
Qed.

(** A maximum of a non-empty list exists (total preorder). *)
Lemma exists_max : forall l, l <> [] -> exists m, In m l /\ forall y, In y l -> ge m y = true.
Proof.
  induction l as [|x t IH]; intros Hl; [contradiction|].
  destruct t as [|x' t'].
  - exists x; split; [left; reflexivity|]; intros y [Hy|[]]; subst; apply ge_refl.
  - destruct IH as [m [Hm Hall]]; [discriminate|].
    destruct (ge x m) eqn:Hxm.
    + exists x; split; [left; reflexivity|]; intros y [Hy|Hy]; [subst; apply ge_refl|].
      apply (ge_trans x m y); [exact Hxm | apply Hall; exact Hy].
    + exists m; split; [right; exact Hm|]; intros y [Hy|Hy]; [subst|apply Hall; exact Hy].
      destruct (ge_total m y); [assumption | congruence].
Qed.

(** ** An optimal human is never UNCLASSIFIED. *)
Theorem optimal_never_unclassified : forall R H c,
  hchoice R H = Some c -> classify R H c <> UNCLASSIFIED.
Proof.
  intros R H c Hc.
  destruct (hchoice_spec R H c Hc) as [HcH HcM].
  unfold classify; destruct (inb c R) eqn:HcR; simpl; [|discriminate].
  apply inb_iff in HcR.
  assert (Hloc : loc R H <> HUMAN_ONLY).
  { unfold loc.
    destruct (exists_max (R ++ H)) as [m [Hm Hmall]].
    { destruct R; [contradiction | discriminate]. }
    destruct (existsb (fun x => attains R H x && inb x H) R) eqn:E1; [discriminate|].
    destruct (existsb (fun x => attains R H x && negb (inb x H)) R) eqn:E2; [discriminate|].
    exfalso; apply in_app_or in Hm.
    destruct (In_dec eq_dec m H) as [HmH | HmH].
    - (* the maximum is in C_H, so c (a maximiser over C_H) attains v*, and c is in C_R *)
      assert (Hatt : attains R H c = true).
      { apply is_max_iff; intros y Hy.
        apply (ge_trans c m y); [apply (proj1 (is_max_iff c H) HcM m HmH) | apply Hmall, Hy]. }
      assert (E1' : existsb (fun x => attains R H x && inb x H) R = true).
      { apply existsb_exists; exists c; split; [exact HcR|].
        rewrite Hatt; apply inb_iff; exact HcH. }
      congruence.
    - destruct Hm as [HmR | HmH']; [|contradiction].
      assert (E2' : existsb (fun x => attains R H x && negb (inb x H)) R = true).
      { apply existsb_exists; exists m; split; [exact HmR|].
        apply andb_true_iff; split; [apply is_max_iff; exact Hmall|].
        apply negb_true_iff, inb_false; exact HmH. }
      congruence. }
  destruct (rel R H), (loc R H); try discriminate; contradiction.
Qed.

(** ** C9: with one master order, both orientations non-DETECTABLE => the same choice.
    The master order is any strict order [lt] (e.g. position in the master list); every set
    is listed in increasing master order ([StronglySorted lt]). *)
Variable lt : X -> X -> Prop.
Hypothesis lt_irrefl : forall x, ~ lt x x.
Hypothesis lt_trans : forall x y z, lt x y -> lt y z -> lt x z.

Lemma find_first : forall (p : X -> bool) l b a,
  StronglySorted lt l -> find p l = Some b -> In a l -> p a = true -> b = a \/ lt b a.
Proof.
  intros p l; induction l as [|x t IH]; intros b a Hs Hf Ha Hpa; [discriminate|].
  simpl in Hf; apply StronglySorted_inv in Hs; destruct Hs as [Hst Hfa].
  destruct (p x) eqn:Hpx.
  - inversion Hf; subst b; destruct Ha as [Ha|Ha]; [left; exact Ha|].
    right; rewrite Forall_forall in Hfa; apply Hfa, Ha.
  - destruct Ha as [Ha|Ha]; [subst; congruence|]; apply (IH b a Hst Hf Ha Hpa).
Qed.

Theorem c9_shared_choice : forall Cx Cy a b,
  StronglySorted lt Cx -> StronglySorted lt Cy ->
  hchoice Cy Cx = Some a ->   (* orientation <C_R = Cy, C_H = Cx> *)
  hchoice Cx Cy = Some b ->   (* orientation <C_R = Cx, C_H = Cy> *)
  In a Cy -> In b Cx ->        (* both orientations non-DETECTABLE *)
  a = b.
Proof.
  intros Cx Cy a b Hsx Hsy Ha Hb HaY HbX.
  destruct (hchoice_spec _ _ _ Ha) as [HaX HaM].
  destruct (hchoice_spec _ _ _ Hb) as [HbY HbM].
  assert (Fa := hchoice_in_robot _ _ _ Ha HaY).
  assert (Fb := hchoice_in_robot _ _ _ Hb HbX).
  rewrite is_max_iff in HaM, HbM.
  assert (Hab : ge a b = true) by (apply HaM, HbX).
  assert (Hba : ge b a = true) by (apply HbM, HaY).
  (* the two selection predicates agree *)
  set (px := fun x => is_max x Cx && inb x Cy).
  set (py := fun x => is_max x Cy && inb x Cx).
  assert (Hxy : forall e, px e = true -> In e Cx -> py e = true).
  { intros e He HeX; unfold px, py in *; apply andb_true_iff in He; destruct He as [HeM HeY].
    apply andb_true_iff; split; [| apply inb_iff; exact HeX].
    apply is_max_iff; intros y Hy; rewrite is_max_iff in HeM.
    apply (ge_trans e a y); [apply HeM, HaX|].
    apply (ge_trans a b y); [exact Hab | apply HbM, Hy]. }
  assert (Hyx : forall e, py e = true -> In e Cy -> px e = true).
  { intros e He HeY; unfold px, py in *; apply andb_true_iff in He; destruct He as [HeM HeX].
    apply andb_true_iff; split; [| apply inb_iff; exact HeY].
    apply is_max_iff; intros y Hy; rewrite is_max_iff in HeM.
    apply (ge_trans e b y); [apply HeM, HbY|].
    apply (ge_trans b a y); [exact Hba | apply HaM, Hy]. }
  assert (Hpa : px a = true) by (apply find_some in Fa; tauto).
  assert (Hpb : py b = true) by (apply find_some in Fb; tauto).
  destruct (find_first py Cy b a Hsy Fb HaY (Hxy a Hpa HaX)) as [E1|E1];
  destruct (find_first px Cx a b Hsx Fa HbX (Hyx b Hpb HbY)) as [E2|E2];
  try (symmetry; assumption); try assumption.
  exfalso; apply (lt_irrefl a), (lt_trans a b a); assumption.
Qed.

(** ** C7 (paper Sec. 6.2, with the |C_H| >= 2 proviso).
    c is a maximiser over C_H (the optimal human's choice is one, [hchoice_spec]), lies in C_R
    (non-DETECTABLE), is strictly worst in C_R (every other element of C_R has a strictly
    higher class; |C_R| >= 2), and C_H has another element (|C_H| >= 2).  Then the tuple is B3. *)
Theorem c7_strictly_worst_is_B3 : forall R H c,
  In c H -> is_max c H = true -> In c R ->
  (exists r, In r R /\ r <> c) ->
  (forall r, In r R -> r <> c -> ge c r = false) ->
  (exists h, In h H /\ h <> c) ->
  classify R H c = B D3.
Proof.
  intros R H c HcH HcM HcR [r [HrR Hrc]] Hworst [h [HhH Hhc]].
  rewrite is_max_iff in HcM.
  (* every other element of C_R lies outside C_H *)
  assert (Hout : forall x, In x R -> x <> c -> ~ In x H).
  { intros x HxR Hxc HxH; assert (G := HcM x HxH); rewrite (Hworst x HxR Hxc) in G; discriminate. }
  assert (HrH : ~ In r H) by (apply Hout; assumption).
  assert (HhR : ~ In h R) by (intros HhR; apply (Hout h HhR Hhc), HhH).
  assert (Hrel : rel R H = INTERSECTING).
  { unfold rel.
    destruct (subsetb R H) eqn:E1.
    { exfalso; apply HrH, (proj1 (subsetb_iff R H) E1), HrR. }
    destruct (subsetb H R) eqn:E2.
    { exfalso; apply HhR, (proj1 (subsetb_iff H R) E2), HhH. }
    assert (Hex : existsb (fun x => inb x H) R = true).
    { apply existsb_exists; exists c; split; [exact HcR | apply inb_iff; exact HcH]. }
    rewrite Hex; reflexivity. }
  assert (Hloc : loc R H = ROBOT_ONLY).
  { unfold loc.
    assert (E1 : existsb (fun x => attains R H x && inb x H) R = false).
    { apply not_true_iff_false; intros E; apply existsb_exists in E.
      destruct E as [x [HxR Hx]]; apply andb_true_iff in Hx; destruct Hx as [Hatt HxH].
      apply inb_iff in HxH.
      destruct (eq_dec x c) as [Exc|Exc]; [| exact (Hout x HxR Exc HxH)].
      subst x; unfold attains in Hatt; rewrite is_max_iff in Hatt.
      assert (G := Hatt r (in_or_app _ _ _ (or_introl HrR))).
      rewrite (Hworst r HrR Hrc) in G; discriminate. }
    rewrite E1.
    destruct (exists_max (R ++ H)) as [m [Hm Hmall]].
    { destruct R; [contradiction | discriminate]. }
    assert (HmH : ~ In m H).
    { intros HmH; assert (Hcr : ge c r = true).
      { apply (ge_trans c m r); [apply HcM, HmH | apply Hmall, in_or_app; left; exact HrR]. }
      rewrite (Hworst r HrR Hrc) in Hcr; discriminate. }
    assert (HmR : In m R) by (apply in_app_or in Hm; destruct Hm; [assumption | contradiction]).
    assert (E2 : existsb (fun x => attains R H x && negb (inb x H)) R = true).
    { apply existsb_exists; exists m; split; [exact HmR|].
      apply andb_true_iff; split; [apply is_max_iff; exact Hmall|].
      apply negb_true_iff, inb_false; exact HmH. }
    rewrite E2; reflexivity. }
  unfold classify.
  assert (E : inb c R = true) by (apply inb_iff; exact HcR).
  rewrite E, Hrel, Hloc; reflexivity.
Qed.

(** C7 for the optimal human's choice itself. *)
Corollary c7_optimal_human : forall R H c,
  hchoice R H = Some c -> In c R ->
  (exists r, In r R /\ r <> c) ->
  (forall r, In r R -> r <> c -> ge c r = false) ->
  (exists h, In h H /\ h <> c) ->
  classify R H c = B D3.
Proof.
  intros R H c Hc HcR Hr Hw Hh; destruct (hchoice_spec R H c Hc) as [HcH HcM].
  apply c7_strictly_worst_is_B3; assumption.
Qed.


(** C7 with |C_H| = 1 (paper Sec. 6.2): C_H = [c] with c strictly worst in C_R (|C_R| >= 2).
    The optimal human picks c and the tuple is B2: B2 can make the human's choice the worst
    of C_R, for every size of C_R. *)
Theorem c7_singleton_is_B2 : forall R c,
  In c R ->
  (exists r, In r R /\ r <> c) ->
  (forall r, In r R -> r <> c -> ge c r = false) ->
  hchoice R [c] = Some c /\ classify R [c] c = B D2.
Proof.
  intros R c HcR [r [HrR Hrc]] Hworst.
  assert (EcR : inb c R = true) by (apply inb_iff; exact HcR).
  split.
  { unfold hchoice; simpl; rewrite ge_refl, EcR; reflexivity. }
  assert (Hrel : rel R [c] = SUPERSET).
  { unfold rel.
    destruct (subsetb R [c]) eqn:E1.
    { exfalso; destruct (proj1 (subsetb_iff R [c]) E1 r HrR) as [E|[]]; apply Hrc; symmetry; exact E. }
    assert (E2 : subsetb [c] R = true).
    { apply subsetb_iff; intros x [E|[]]; subst x; exact HcR. }
    rewrite E2; reflexivity. }
  assert (Hloc : loc R [c] = ROBOT_ONLY).
  { unfold loc.
    assert (E1 : existsb (fun x => attains R [c] x && inb x [c]) R = false).
    { apply not_true_iff_false; intros E; apply existsb_exists in E.
      destruct E as [x [HxR Hx]]; apply andb_true_iff in Hx; destruct Hx as [Hatt HxH].
      apply inb_iff in HxH; destruct HxH as [E|[]]; subst x.
      unfold attains in Hatt; rewrite is_max_iff in Hatt.
      assert (G := Hatt r (in_or_app _ _ _ (or_introl HrR))).
      rewrite (Hworst r HrR Hrc) in G; discriminate. }
    rewrite E1.
    destruct (exists_max (R ++ [c])) as [m [Hm Hmall]].
    { destruct R; [contradiction | discriminate]. }
    assert (Hmc : m <> c).
    { intros E; subst m.
      assert (G := Hmall r (in_or_app _ _ _ (or_introl HrR))).
      rewrite (Hworst r HrR Hrc) in G; discriminate. }
    assert (HmR : In m R).
    { apply in_app_or in Hm; destruct Hm as [Hm|[E|[]]]; [exact Hm | congruence]. }
    assert (E2 : existsb (fun x => attains R [c] x && negb (inb x [c])) R = true).
    { apply existsb_exists; exists m; split; [exact HmR|].
      apply andb_true_iff; split; [apply is_max_iff; exact Hmall|].
      apply negb_true_iff, inb_false; intros [E|[]]; congruence. }
    rewrite E2; reflexivity. }
  unfold classify; rewrite EcR, Hrel, Hloc; reflexivity.
Qed.


End Classify.

(** ** Instances of the tie-class comparison.
    (1) Exact ties on Q ([tol = 0]): x's class is at least y's iff v y <= v x.
    (2) The SPEC 2.2 revised rule for any [tol >= 0]: the union's values are sorted and cut
        where a gap exceeds tol; [cls x] is the index of x's class (higher = better).  Any
        such index gives a transitive, total comparison; it is computed once per tuple, so a
        tuple and its swap share it, which is all that [c9_shared_choice] needs. *)
Definition ge_Q {X : Type} (v : X -> Q) (x y : X) : bool := Qle_bool (v y) (v x).

Lemma ge_Q_trans : forall (X : Type) (v : X -> Q) x y z,
  ge_Q v x y = true -> ge_Q v y z = true -> ge_Q v x z = true.
Proof.
  intros X v x y z; unfold ge_Q; rewrite !Qle_bool_iff; intros H1 H2.
  apply (Qle_trans _ (v y)); assumption.
Qed.

Lemma ge_Q_total : forall (X : Type) (v : X -> Q) x y, ge_Q v x y = true \/ ge_Q v y x = true.
Proof.
  intros X v x y; unfold ge_Q; rewrite !Qle_bool_iff.
  destruct (Qlt_le_dec (v x) (v y)) as [H|H]; [right; apply Qlt_le_weak; exact H | left; exact H].
Qed.

Definition ge_cls {X : Type} (cls : X -> nat) (x y : X) : bool := Nat.leb (cls y) (cls x).

Lemma ge_cls_trans : forall (X : Type) (cls : X -> nat) x y z,
  ge_cls cls x y = true -> ge_cls cls y z = true -> ge_cls cls x z = true.
Proof. intros X cls x y z; unfold ge_cls; rewrite !Nat.leb_le; lia. Qed.

Lemma ge_cls_total : forall (X : Type) (cls : X -> nat) x y,
  ge_cls cls x y = true \/ ge_cls cls y x = true.
Proof. intros X cls x y; unfold ge_cls; rewrite !Nat.leb_le; lia. Qed.

(** C9 with exact rational rewards (tol = 0). *)
Corollary c9_exact_Q : forall (X : Type) (eq_dec : forall x y : X, {x = y} + {x <> y})
  (v : X -> Q) (lt : X -> X -> Prop),
  (forall x, ~ lt x x) -> (forall x y z, lt x y -> lt y z -> lt x z) ->
  forall Cx Cy a b,
  StronglySorted lt Cx -> StronglySorted lt Cy ->
  hchoice X eq_dec (ge_Q v) Cy Cx = Some a -> hchoice X eq_dec (ge_Q v) Cx Cy = Some b ->
  In a Cy -> In b Cx -> a = b.
Proof.
  intros X eq_dec v lt Hirr Htr.
  apply (c9_shared_choice X eq_dec (ge_Q v) (ge_Q_trans X v) lt Hirr Htr).
Qed.

(** C9 with tie classes for any tol (the class index [cls] of the union). *)
Corollary c9_tie_classes : forall (X : Type) (eq_dec : forall x y : X, {x = y} + {x <> y})
  (cls : X -> nat) (lt : X -> X -> Prop),
  (forall x, ~ lt x x) -> (forall x y z, lt x y -> lt y z -> lt x z) ->
  forall Cx Cy a b,
  StronglySorted lt Cx -> StronglySorted lt Cy ->
  hchoice X eq_dec (ge_cls cls) Cy Cx = Some a -> hchoice X eq_dec (ge_cls cls) Cx Cy = Some b ->
  In a Cy -> In b Cx -> a = b.
Proof.
  intros X eq_dec cls lt Hirr Htr.
  apply (c9_shared_choice X eq_dec (ge_cls cls) (ge_cls_trans X cls) lt Hirr Htr).
Qed.

(** ** Sanity: the definitions compute the examples of proofs/test_common.py.
    Choices a, b, c, d are 0, 1, 2, 3 with rewards 3, 2, 1, 0. *)
Definition v_ex (x : nat) : Q := inject_Z (Z.of_nat (3 - x)).
Definition code_ex (R H : list nat) : code :=
  match hchoice nat Nat.eq_dec (ge_Q v_ex) R H with
  | Some c => classify nat Nat.eq_dec (ge_Q v_ex) R H c
  | None => INVALID
  end.

Example ex_A1 : code_ex [0%nat; 1%nat] [0%nat; 1%nat; 2%nat] = A D1. Proof. reflexivity. Qed.
Example ex_A2 : code_ex [0%nat; 1%nat; 2%nat] [0%nat; 1%nat] = A D2. Proof. reflexivity. Qed.
Example ex_A3 : code_ex [0%nat; 1%nat; 3%nat] [0%nat; 2%nat] = A D3. Proof. reflexivity. Qed.
Example ex_B2 : code_ex [0%nat; 1%nat; 2%nat] [1%nat; 2%nat] = B D2. Proof. reflexivity. Qed.
Example ex_B3 : code_ex [0%nat; 2%nat] [2%nat; 3%nat] = B D3. Proof. reflexivity. Qed.
Example ex_DET : code_ex [0%nat; 2%nat] [1%nat; 2%nat] = DETECTABLE. Proof. reflexivity. Qed.
Example ex_EXACT : code_ex [0%nat; 1%nat] [1%nat; 0%nat] = EXACT. Proof. reflexivity. Qed.
Example ex_UNCL : classify nat Nat.eq_dec (ge_Q v_ex) [1%nat; 2%nat] [0%nat; 1%nat; 2%nat] 2%nat = UNCLASSIFIED.
Proof. reflexivity. Qed.

