<!-- The empty cell with the default six iGPS transmitters (scenarios/fork_lug_docking.toml). -->
<mujoco model="cell scene">
  <include file="cell.xml"/>
  <asset><model name="transmitter" file="transmitter.xml"/></asset>
  <worldbody>
    <frame pos="-5.5 -4.5 4.0" euler="0 0 0.5236"><attach model="transmitter" body="transmitter" prefix="igps1/"/></frame>
    <frame pos="-5.5 4.5 4.2" euler="0 0 -0.5236"><attach model="transmitter" body="transmitter" prefix="igps2/"/></frame>
    <frame pos="1.0 -4.8 4.5" euler="0 0 1.5708"><attach model="transmitter" body="transmitter" prefix="igps3/"/></frame>
    <frame pos="1.5 4.8 4.0" euler="0 0 -1.5708"><attach model="transmitter" body="transmitter" prefix="igps4/"/></frame>
    <frame pos="5.6 -4.0 4.3" euler="0 0 2.5307"><attach model="transmitter" body="transmitter" prefix="igps5/"/></frame>
    <frame pos="5.6 4.0 3.8" euler="0 0 -2.5307"><attach model="transmitter" body="transmitter" prefix="igps6/"/></frame>
  </worldbody>
</mujoco>
