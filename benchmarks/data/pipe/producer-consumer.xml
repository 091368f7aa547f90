<?pipe.petrinet.xml version="1.0" encoding="iso-8859-1"?>
<pnml>
<net id="Net-One" type="P/T net">
<place id="P0">
<graphics>
<position x="151.0" y="91.0"/>
</graphics>
<name>
<value>P0</value>
<graphics/>
</name>
<initialMarking>
<value>1</value>
<graphics>
<offset x="0.0" y="0.0"/>
</graphics>
</initialMarking>
</place>
<place id="P1">
<graphics>
<position x="151.0" y="211.0"/>
</graphics>
<name>
<value>P1</value>
<graphics/>
</name>
<initialMarking>
<value>0</value>
<graphics>
<offset x="0.0" y="0.0"/>
</graphics>
</initialMarking>
</place>
<place id="P2">
<graphics>
<position x="151.0" y="331.0"/>
</graphics>
<name>
<value>P2</value>
<graphics/>
</name>
<initialMarking>
<value>0</value>
<graphics>
<offset x="0.0" y="0.0"/>
</graphics>
</initialMarking>
</place>
<place id="P3">
<graphics>
<position x="421.0" y="91.0"/>
</graphics>
<name>
<value>P3</value>
<graphics/>
</name>
<initialMarking>
<value>1</value>
<graphics>
<offset x="0.0" y="0.0"/>
</graphics>
</initialMarking>
</place>
<place id="P4">
<graphics>
<position x="421.0" y="211.0"/>
</graphics>
<name>
<value>P4</value>
<graphics/>
</name>
<initialMarking>
<value>0</value>
<graphics>
<offset x="0.0" y="0.0"/>
</graphics>
</initialMarking>
</place>
<place id="P5">
<graphics>
<position x="421.0" y="331.0"/>
</graphics>
<name>
<value>P5</value>
<graphics/>
</name>
<initialMarking>
<value>0</value>
<graphics>
<offset x="0.0" y="0.0"/>
</graphics>
</initialMarking>
</place>
<place id="P6">
<graphics>
<position x="286.0" y="181.0"/>
</graphics>
<name>
<value>P6</value>
<graphics/>
</name>
<initialMarking>
<value>0</value>
<graphics>
<offset x="0.0" y="0.0"/>
</graphics>
</initialMarking>
</place>
<place id="P7">
<graphics>
<position x="286.0" y="271.0"/>
</graphics>
<name>
<value>P7</value>
<graphics/>
</name>
<initialMarking>
<value>3</value>
<graphics>
<offset x="0.0" y="0.0"/>
</graphics>
</initialMarking>
</place>
<transition id="T0">
<graphics>
<position x="151.0" y="151.0"/>
</graphics>
<name>
<value>T0</value>
<graphics/>
</name>
<orientation>
<value>90</value>
</orientation>
<rate>
<value>1.0</value>
</rate>
<timed>
<value>false</value>
</timed>
</transition>
<transition id="T1">
<graphics>
<position x="421.0" y="151.0"/>
</graphics>
<name>
<value>T1</value>
<graphics/>
</name>
<orientation>
<value>90</value>
</orientation>
<rate>
<value>1.0</value>
</rate>
<timed>
<value>false</value>
</timed>
</transition>
<transition id="T2">
<graphics>
<position x="421.0" y="286.0"/>
</graphics>
<name>
<value>T2</value>
<graphics/>
</name>
<orientation>
<value>90</value>
</orientation>
<rate>
<value>1.0</value>
</rate>
<timed>
<value>false</value>
</timed>
</transition>
<transition id="T3">
<graphics>
<position x="151.0" y="286.0"/>
</graphics>
<name>
<value>T3</value>
<graphics/>
</name>
<orientation>
<value>90</value>
</orientation>
<rate>
<value>1.0</value>
</rate>
<timed>
<value>false</value>
</timed>
</transition>
<transition id="T4">
<graphics>
<position x="61.0" y="211.0"/>
</graphics>
<name>
<value>T4</value>
<graphics/>
</name>
<orientation>
<value>90</value>
</orientation>
<rate>
<value>1.0</value>
</rate>
<timed>
<value>true</value>
</timed>
</transition>
<transition id="T5">
<graphics>
<position x="526.0" y="211.0"/>
</graphics>
<name>
<value>T5</value>
<graphics/>
</name>
<orientation>
<value>90</value>
</orientation>
<rate>
<value>1.0</value>
</rate>
<timed>
<value>true</value>
</timed>
</transition>
<arc id="P0 to T0" source="P0" target="T0">
<graphics/>
<inscription>
<value>1</value>
<graphics/>
</inscription>
<arcpath id="000" x="162" y="117" curvePoint="false"/>
<arcpath id="001" x="162" y="157" curvePoint="false"/>
</arc>
<arc id="P1 to T3" source="P1" target="T3">
<graphics/>
<inscription>
<value>1</value>
<graphics/>
</inscription>
<arcpath id="000" x="162" y="237" curvePoint="false"/>
<arcpath id="001" x="162" y="292" curvePoint="false"/>
</arc>
<arc id="P2 to T4" source="P2" target="T4">
<graphics/>
<inscription>
<value>1</value>
<graphics/>
</inscription>
<arcpath id="000" x="152" y="330" curvePoint="false"/>
<arcpath id="001" x="71" y="226" curvePoint="false"/>
</arc>
<arc id="P3 to T1" source="P3" target="T1">
<graphics/>
<inscription>
<value>1</value>
<graphics/>
</inscription>
<arcpath id="000" x="432" y="117" curvePoint="false"/>
<arcpath id="001" x="432" y="157" curvePoint="false"/>
</arc>
<arc id="P4 to T2" source="P4" target="T2">
<graphics/>
<inscription>
<value>1</value>
<graphics/>
</inscription>
<arcpath id="000" x="432" y="237" curvePoint="false"/>
<arcpath id="001" x="432" y="292" curvePoint="false"/>
</arc>
<arc id="P5 to T5" source="P5" target="T5">
<graphics/>
<inscription>
<value>1</value>
<graphics/>
</inscription>
<arcpath id="000" x="442" y="330" curvePoint="false"/>
<arcpath id="001" x="536" y="226" curvePoint="false"/>
</arc>
<arc id="P6 to T1" source="P6" target="T1">
<graphics/>
<inscription>
<value>1</value>
<graphics/>
</inscription>
<arcpath id="000" x="311" y="188" curvePoint="false"/>
<arcpath id="001" x="417" y="161" curvePoint="false"/>
</arc>
<arc id="P7 to T0" source="P7" target="T0">
<graphics/>
<inscription>
<value>1</value>
<graphics/>
</inscription>
<arcpath id="000" x="285" y="272" curvePoint="false"/>
<arcpath id="001" x="166" y="167" curvePoint="false"/>
</arc>
<arc id="T0 to P1" source="T0" target="P1">
<graphics/>
<inscription>
<value>1</value>
<graphics/>
</inscription>
<arcpath id="000" x="156" y="166" curvePoint="false"/>
<arcpath id="001" x="158" y="207" curvePoint="false"/>
</arc>
<arc id="T0 to P6" source="T0" target="P6">
<graphics/>
<inscription>
<value>1</value>
<graphics/>
</inscription>
<arcpath id="000" x="176" y="162" curvePoint="false"/>
<arcpath id="001" x="282" y="187" curvePoint="false"/>
</arc>
<arc id="T1 to P4" source="T1" target="P4">
<graphics/>
<inscription>
<value>1</value>
<graphics/>
</inscription>
<arcpath id="000" x="436" y="167" curvePoint="false"/>
<arcpath id="001" x="428" y="207" curvePoint="false"/>
</arc>
<arc id="T1 to P7" source="T1" target="P7">
<graphics/>
<inscription>
<value>1</value>
<graphics/>
</inscription>
<arcpath id="000" x="426" y="166" curvePoint="false"/>
<arcpath id="001" x="307" y="271" curvePoint="false"/>
</arc>
<arc id="T2 to P5" source="T2" target="P5">
<graphics/>
<inscription>
<value>1</value>
<graphics/>
</inscription>
<arcpath id="000" x="431" y="301" curvePoint="false"/>
<arcpath id="001" x="428" y="327" curvePoint="false"/>
</arc>
<arc id="T3 to P2" source="T3" target="P2">
<graphics/>
<inscription>
<value>1</value>
<graphics/>
</inscription>
<arcpath id="000" x="161" y="301" curvePoint="false"/>
<arcpath id="001" x="158" y="327" curvePoint="false"/>
</arc>
<arc id="T4 to P0" source="T4" target="P0">
<graphics/>
<inscription>
<value>1</value>
<graphics/>
</inscription>
<arcpath id="000" x="72" y="217" curvePoint="false"/>
<arcpath id="001" x="151" y="112" curvePoint="false"/>
</arc>
<arc id="T5 to P3" source="T5" target="P3">
<graphics/>
<inscription>
<value>1</value>
<graphics/>
</inscription>
<arcpath id="000" x="537" y="217" curvePoint="false"/>
<arcpath id="001" x="442" y="113" curvePoint="false"/>
</arc>
</net>
</pnml>
