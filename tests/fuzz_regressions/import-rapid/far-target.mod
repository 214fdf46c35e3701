MODULE PP_rect_0to3
  ! Pivot Planner 0.0.0-test: a pivot plan as RAPID for an ABB IRB 140 on an IRC5.
  ! Exported 2026-01-02T03:04:05Z by Golden Tester.
  ! Units: mm, degrees, s. Positions are in the work object wPivotTable (the table
  ! frame, z up, table top at z = 0).
  ! Signals (from the I/O configuration): doGripClose closes the gripper,
  ! doGripOpen opens it.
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
  ! Operator: set the block on the table with facet 0 down, its frame's origin at
  ! (0.0, 0.0, 15.0) mm in wPivotTable (its centre of mass at (0.0, 0.0) mm),
  ! turned by the quaternion [1.000000, 0.000000, 0.000000, 0.000000]; the grasp
  ! axis then runs at 90.0 deg from the table's x axis. Set the gripper's force to
  ! 20 N.

  LOCAL PERS tooldata tPivotGripper := [TRUE,[[0,0,150],[1,0,0,0]],[0.9,[0,0,55],[1,0,0,0],0,0,0]];
  LOCAL PERS wobjdata wPivotTable := [FALSE,TRUE,"",[[500,0,0],[1,0,0,0]],[[0,0,0],[1,0,0,0]]];
  LOCAL CONST robtarget pApproach := [[-28,0,65],[0,0,1,0],[0,0,0,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
  LOCAL CONST robtarget pGrasp := [[-28,0,15],[0,0,1,0],[0,0,0,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
  LOCAL CONST robtarget pW1 := [[-28,0,39.94],[0,0,1,0],[0,0,0,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
  LOCAL CONST robtarget pW2 := [[-30.587,0,60.035],[0,0,1,0],[0,0,0,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
  LOCAL CONST robtarget pW3 := [[-29.46,0,67.769],[0,0,1,0],[0,0,0,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
  LOCAL CONST robtarget pW4 := [[-25.014,0,4294967295],[0,0,1,0],[0,0,0,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
  LOCAL CONST robtarget pSetDown := [[-25.014,0,69.537],[0,0,1,0],[0,0,0,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
  LOCAL CONST robtarget pRetreat := [[-25.014,0,119.537],[0,0,1,0],[0,0,0,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
  LOCAL CONST speeddata vApproach := [500,500,5000,1000];
  LOCAL CONST speeddata vW1 := [814.918,500,5000,1000];
  LOCAL CONST speeddata vW2 := [189.771,500,5000,1000];
  LOCAL CONST speeddata vW3 := [20,500,5000,1000];
  LOCAL CONST speeddata vW4 := [506.906,500,5000,1000];
  LOCAL CONST speeddata vSetDown := [100,500,5000,1000];

  ! rect_0to3: facet 0 -> facet 3 (direct), from fixtures/seq.2.json
  ! Tool y along +grasp axis; configuration cfx 0 throughout.
  PROC rect_0to3()
    ConfJ \On;
    ConfL \On;
    ! Open the gripper (its full stroke) before the approach.
    SetDO doGripClose, 0;
    SetDO doGripOpen, 1;
    WaitTime 2.42;
    MoveJ pApproach, vApproach, fine, tPivotGripper \WObj:=wPivotTable;
    AccSet 100, 100;
    PathAccLim TRUE \AccMax:=20, TRUE \DecelMax:=20;
    MoveL pGrasp, vApproach, fine, tPivotGripper \WObj:=wPivotTable;
    ! Close: 0.569 s for 20 mm of travel at the gripper's speed.
    SetDO doGripOpen, 0;
    SetDO doGripClose, 1;
    WaitTime 0.57;
    ! The pivot path.
    MoveL pW1, vW1, fine, tPivotGripper \WObj:=wPivotTable;
    MoveL pW2, vW2, fine, tPivotGripper \WObj:=wPivotTable;
    MoveL pW3, vW3, fine, tPivotGripper \WObj:=wPivotTable;
    MoveL pW4, vW4, fine, tPivotGripper \WObj:=wPivotTable;
    ! Set down, then open at the stop point.
    MoveL pSetDown, vSetDown, fine, tPivotGripper \WObj:=wPivotTable;
    SetDO doGripClose, 0;
    SetDO doGripOpen, 1;
    WaitTime 0.57;
    MoveL pRetreat, vApproach, fine, tPivotGripper \WObj:=wPivotTable;
    PathAccLim FALSE, FALSE;
  ENDPROC
ENDMODULE
