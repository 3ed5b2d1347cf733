<robot name="bad"><link name="a"/><link name="b"/><link name="c"/>
  <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 0"/><limit lower="1" upper="-1" effort="0" velocity="1"/></joint>
  <joint name="k" type="floating"><parent link="b"/><child link="c"/></joint></robot>
