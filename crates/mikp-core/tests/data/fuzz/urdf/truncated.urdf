<robot name="t"><link name="a"/><joint name="j" type="revolute"><parent link="a"/>
