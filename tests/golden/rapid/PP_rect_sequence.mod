MODULE PP_rect
  ! Pivot Planner 0.0.0-test: a pivot plan as RAPID for an ABB IRB 140 on an IRC5.
  ! Exported 2026-01-02T03:04:05Z by Golden Tester.
  ! Units: mm, degrees, s. Positions are in the work object wPivotTable (the table
  ! frame, z up, table top at z = 0).
  ! Signals (from the I/O configuration): doGripClose closes the gripper,
  ! doGripOpen opens it.
  !
  ! Routine rect_2to0:
  ! Plan file: fixtures/seq.1.json
  ! Hash: sha256:a32cd8963f4b1326747dddb741ec76f1ce06896d3dc5895f7db3c023a6d385d5
  ! Block: rect, 0.066 kg, 8 hull vertices. Pivot: facet 2 -> facet 0 (direct).
  ! Predicted: lands on facet 0 (the goal), capture margin 56.3 deg, release at
  ! 0.319 s, action 1.65 s.
  ! Robust: statistics from an older version (100% of 32 draws).
  ! 3D verified: 100% of 32 replayed draws land (verified).
  ! Model: damping 2.000e-4 N m s, Coulomb 1.736e-3 N m, grip force 20 N,
  ! restitution 0.1.
  ! The plan assumes a TCP acceleration of 20.00 m/s^2, commanded with PathAccLim
  ! (AccSet 100 lets the controller reach it).
  ! Approval: approved by Test Engineer at 2026-11-30T00:53:20Z.
  ! Approval note: golden fixture
  ! Operator: set the block on the table with facet 2 down, its frame's origin at
  ! (0.0, 0.0, 35.0) mm in wPivotTable (its centre of mass at (0.0, 0.0) mm),
  ! turned by the quaternion [0.707107, 0.000000, -0.707107, 0.000000]; the grasp
  ! axis then runs at 90.0 deg from the table's x axis. Set the gripper's force to
  ! 20 N.
  !
  ! Routine rect_0to3:
  ! Plan file: fixtures/seq.2.json
  ! Hash: sha256:84b567347f9d50f95beb50a2781b8182702acdaeba9c95f9ad691d43d1f113e7
  ! Block: rect, 0.066 kg, 8 hull vertices. Pivot: facet 0 -> facet 3 (direct).
  ! Predicted: lands on facet 3 (the goal), capture margin 23.2 deg, release at
  ! 0.778 s, action 2.11 s.
  ! Robust: statistics from an older version (100% of 32 draws).
  ! 3D verified: 100% of 32 replayed draws land (verified).
  ! Model: damping 2.000e-4 N m s, Coulomb 1.736e-3 N m, grip force 20 N,
  ! restitution 0.1.
  ! The plan assumes a TCP acceleration of 20.00 m/s^2, commanded with PathAccLim
  ! (AccSet 100 lets the controller reach it).
  ! Approval: approved by Test Engineer at 2026-11-30T00:53:20Z.
  ! Approval note: golden fixture
  ! Operator: the hop before leaves the block on the table with facet 0 down, its
  ! frame's origin at (-6.6, 0.0, 15.0) mm in wPivotTable (its centre of mass at
  ! (-6.6, 0.0) mm), turned by the quaternion [1.000000, 0.000000, 0.000000,
  ! 0.000000]; the grasp axis then runs at 90.0 deg from the table's x axis. Set
  ! the gripper's force to 20 N.

  LOCAL PERS tooldata tPivotGripper := [TRUE,[[0,0,150],[1,0,0,0]],[0.9,[0,0,55],[1,0,0,0],0,0,0]];
  LOCAL PERS wobjdata wPivotTable := [FALSE,TRUE,"",[[500,0,0],[1,0,0,0]],[[0,0,0],[1,0,0,0]]];
  LOCAL CONST robtarget p1Approach := [[-8,0,85],[0,0,1,0],[0,0,0,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
  LOCAL CONST robtarget p1Grasp := [[-8,0,35],[0,0,1,0],[0,0,0,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
  LOCAL CONST robtarget p1W1 := [[-8.434,0,39.985],[0,0,1,0],[0,0,0,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
  LOCAL CONST robtarget p1W2 := [[-8.565,0,40.118],[0,0,1,0],[0,0,0,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
  LOCAL CONST robtarget p1W3 := [[-8.206,0,49.827],[0,0,1,0],[0,0,0,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
  LOCAL CONST robtarget p1W4 := [[-6.648,0,55.321],[0,0,1,0],[0,0,0,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
  LOCAL CONST robtarget p1SetDown := [[-6.648,0,44.146],[0,0,1,0],[0,0,0,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
  LOCAL CONST robtarget p1Retreat := [[-6.648,0,94.146],[0,0,1,0],[0,0,0,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
  LOCAL CONST speeddata v1Approach := [500,500,5000,1000];
  LOCAL CONST speeddata v1W1 := [218.986,500,5000,1000];
  LOCAL CONST speeddata v1W2 := [222.323,500,5000,1000];
  LOCAL CONST speeddata v1W3 := [180.802,500,5000,1000];
  LOCAL CONST speeddata v1W4 := [164.932,500,5000,1000];
  LOCAL CONST speeddata v1SetDown := [100,500,5000,1000];
  LOCAL CONST robtarget p2Approach := [[-34.65,0,65],[0,0,1,0],[0,0,0,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
  LOCAL CONST robtarget p2Grasp := [[-34.65,0,15],[0,0,1,0],[0,0,0,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
  LOCAL CONST robtarget p2W1 := [[-34.65,0,39.94],[0,0,1,0],[0,0,0,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
  LOCAL CONST robtarget p2W2 := [[-37.236,0,60.035],[0,0,1,0],[0,0,0,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
  LOCAL CONST robtarget p2W3 := [[-36.109,0,67.769],[0,0,1,0],[0,0,0,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
  LOCAL CONST robtarget p2W4 := [[-31.663,0,78.451],[0,0,1,0],[0,0,0,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
  LOCAL CONST robtarget p2SetDown := [[-31.663,0,69.537],[0,0,1,0],[0,0,0,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
  LOCAL CONST robtarget p2Retreat := [[-31.663,0,119.537],[0,0,1,0],[0,0,0,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
  LOCAL CONST speeddata v2Approach := [500,500,5000,1000];
  LOCAL CONST speeddata v2W1 := [814.918,500,5000,1000];
  LOCAL CONST speeddata v2W2 := [189.771,500,5000,1000];
  LOCAL CONST speeddata v2W3 := [20,500,5000,1000];
  LOCAL CONST speeddata v2W4 := [506.906,500,5000,1000];
  LOCAL CONST speeddata v2SetDown := [100,500,5000,1000];

  ! rect_2to0: facet 2 -> facet 0 (direct), from fixtures/seq.1.json
  ! Tool y along +grasp axis; configuration cfx 0 throughout.
  PROC rect_2to0()
    ConfJ \On;
    ConfL \On;
    ! Open the gripper (its full stroke) before the approach.
    SetDO doGripClose, 0;
    SetDO doGripOpen, 1;
    WaitTime 2.42;
    MoveJ p1Approach, v1Approach, fine, tPivotGripper \WObj:=wPivotTable;
    AccSet 100, 100;
    PathAccLim TRUE \AccMax:=20, TRUE \DecelMax:=20;
    MoveL p1Grasp, v1Approach, fine, tPivotGripper \WObj:=wPivotTable;
    ! Close: 0.569 s for 20 mm of travel at the gripper's speed.
    SetDO doGripOpen, 0;
    SetDO doGripClose, 1;
    WaitTime 0.57;
    ! The pivot path.
    MoveL p1W1, v1W1, fine, tPivotGripper \WObj:=wPivotTable;
    MoveL p1W2, v1W2, fine, tPivotGripper \WObj:=wPivotTable;
    MoveL p1W3, v1W3, fine, tPivotGripper \WObj:=wPivotTable;
    MoveL p1W4, v1W4, fine, tPivotGripper \WObj:=wPivotTable;
    ! Set down, then open at the stop point.
    MoveL p1SetDown, v1SetDown, fine, tPivotGripper \WObj:=wPivotTable;
    SetDO doGripClose, 0;
    SetDO doGripOpen, 1;
    WaitTime 0.57;
    MoveL p1Retreat, v1Approach, fine, tPivotGripper \WObj:=wPivotTable;
    PathAccLim FALSE, FALSE;
  ENDPROC

  ! rect_0to3: facet 0 -> facet 3 (direct), from fixtures/seq.2.json
  ! Tool y along +grasp axis; configuration cfx 0 throughout.
  PROC rect_0to3()
    ConfJ \On;
    ConfL \On;
    ! Open the gripper (its full stroke) before the approach.
    SetDO doGripClose, 0;
    SetDO doGripOpen, 1;
    WaitTime 2.42;
    MoveJ p2Approach, v2Approach, fine, tPivotGripper \WObj:=wPivotTable;
    AccSet 100, 100;
    PathAccLim TRUE \AccMax:=20, TRUE \DecelMax:=20;
    MoveL p2Grasp, v2Approach, fine, tPivotGripper \WObj:=wPivotTable;
    ! Close: 0.569 s for 20 mm of travel at the gripper's speed.
    SetDO doGripOpen, 0;
    SetDO doGripClose, 1;
    WaitTime 0.57;
    ! The pivot path.
    MoveL p2W1, v2W1, fine, tPivotGripper \WObj:=wPivotTable;
    MoveL p2W2, v2W2, fine, tPivotGripper \WObj:=wPivotTable;
    MoveL p2W3, v2W3, fine, tPivotGripper \WObj:=wPivotTable;
    MoveL p2W4, v2W4, fine, tPivotGripper \WObj:=wPivotTable;
    ! Set down, then open at the stop point.
    MoveL p2SetDown, v2SetDown, fine, tPivotGripper \WObj:=wPivotTable;
    SetDO doGripClose, 0;
    SetDO doGripOpen, 1;
    WaitTime 0.57;
    MoveL p2Retreat, v2Approach, fine, tPivotGripper \WObj:=wPivotTable;
    PathAccLim FALSE, FALSE;
  ENDPROC

  ! Runs the exported plans in order.
  PROC RunSequence()
    rect_2to0;
    rect_0to3;
  ENDPROC
ENDMODULE
