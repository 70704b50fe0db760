<robot name="t"><link name="a"/><link name="a"/></robot>
