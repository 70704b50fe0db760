<robot name="t"></robot>
