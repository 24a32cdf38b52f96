# `flexifly bench planning`: a DEVELOPMENT set (split `dev3`), written in the fifteenth session by the planner's
# engineer, before any change of that session, to improve the planner by mechanism (not by phrase). It is looked
# at while improving the planner, so it is never a held-out number: the held-out sets are the files named
# bench_phrasings_heldout*.yaml, written by others. Fields as in bench_phrasings.yaml.
#
# `_floor` is a made-up floor plan (no built-in space) for this file's `floor` group only.

_floor:
  - {id: annas_desk, kind: desk, x: 1.0, y: 1.0}
  - {id: desk2, kind: desk, x: 5.0, y: 1.0}
  - {id: armchair1, kind: armchair, x: 1.0, y: 5.0}
  - {id: armchair2, kind: armchair, x: 6.0, y: 5.0}
  - {id: chair1, kind: chair, x: 3.0, y: 6.5}
  - {id: chair2, kind: chair, x: 6.5, y: 2.0}
  - {id: sofa1, kind: sofa, x: 4.0, y: 4.0}
  - {id: grans_recliner, kind: recliner, x: 7.0, y: 6.0}
  - {id: bed1, kind: bed, x: 9.0, y: 1.0}
  - {id: ottoman1, kind: ottoman, x: 2.0, y: 3.0}
  - {id: study_window_1, kind: window, x: 3.0, y: 7.0}

find:
  - {c: "where did i put my specs", legs: [id:camera:present], target: glasses, tags: [colloquial]}
  - {c: "any idea where the car keys went?", legs: [id:camera:present], target: keys}
  - {c: "I can't find my mobile anywhere", legs: [id:camera:present], target: phone}
  - {c: "help me look for my purse", legs: [id:camera:present], target: wallet}
  - {c: "where's my jumper", legs: [id:camera:present], target: jacket, tags: [colloquial]}
  - {c: "have you seen the telly remote", legs: [id:camera:present], target: remote, tags: [colloquial]}
  - {c: "wheres my hedphones", legs: [id:camera:present], target: headphones, tags: [typo]}
  - {c: "my laptop's vanished", legs: [id:camera:present], target: laptop}
  - {c: "find my trainers", legs: [id:camera:present], target: shoes, tags: [colloquial]}
  - {c: "where did the kids leave the ball", legs: [id:camera:present], target: ball}
  - {c: "is my wallet in the kitchen?", legs: [id:camera:present], target: wallet}
  - {c: "where the hell is my charger", legs: [id:camera:present], target: charger, tags: [colloquial]}
  - {c: "can u find my keyss", legs: [id:camera:present], target: keys, tags: [typo]}
  - {c: "where's my brolly", legs: [id:camera:present], target: umbrella, tags: [colloquial]}
  - {c: "locate my earbuds pls", legs: [id:camera:present], target: headphones}
  - {c: "where are my keys 🔑?", legs: [id:camera:present], target: keys}
  - {c: "keys??", legs: [id:camera:present], target: keys}
  - {c: "where did I leave my cellphone", legs: [id:camera:present], target: phone}
  - {c: "I can't see my reading glasses anywhere", legs: [id:camera:present], target: glasses}
  - {c: "where has my handbag got to", legs: [id:camera:present], target: bag, tags: [colloquial]}

person:
  - {c: "is anybody in the bathroom?", legs: [state:camera:present], target: person}
  - {c: "is someone at the door", legs: [state:camera:present], target: person}
  - {c: "is the living room empty?", legs: [state:camera:absent], target: person}
  - {c: "are the kids in the kitchen", legs: [state:camera:present], target: person}
  - {c: "where is grandma", legs: [id:camera:present], target: person}
  - {c: "is there anyone sitting on the sofa", legs: [state:camera:present], target: person}

place:
  - {c: "where's the warmest spot to read", legs: [id:temperature:maximum]}
  - {c: "find me somewhere cool to sit, I'm roasting", legs: [id:temperature:minimum], tags: [indirect]}
  - {c: "I'm freezing, which seat is the cosiest", legs: [id:temperature:maximum], tags: [indirect]}
  - {c: "my skin feels dry, where's the dampest place", legs: [id:humidity:maximum], tags: [indirect, direction]}
  - {c: "where is the least humid spot", legs: [id:humidity:minimum], tags: [direction]}
  - {c: "which spot gets the most sun", legs: [id:light:maximum]}
  - {c: "where can I escape the glare", legs: [id:light:minimum], tags: [indirect]}
  - {c: "I need somewhere shady for my plant", legs: [id:light:minimum]}
  - {c: "I have a headache, find somewhere darker", legs: [id:light:minimum], tags: [indirect]}
  - {c: "where's the air freshest", legs: [id:co2:minimum]}
  - {c: "it's really stuffy in here, where can I get some fresh air", legs: [id:co2:minimum], tags: [indirect, direction]}
  - {c: "find the least dusty corner", legs: [id:pm25:minimum], tags: [direction]}
  - {c: "where is it not too warm", legs: [id:temperature:minimum], tags: [direction]}
  - {c: "somewhere with less light please", legs: [id:light:minimum], tags: [direction]}
  - {c: "I'm sweating buckets, where's the coolest chair", legs: [id:temperature:minimum], tags: [indirect]}
  - {c: "where should I put my basil so it gets lots of light", legs: [id:light:maximum]}
  - {c: "brr I'm chilly, where can I warm up", legs: [id:temperature:maximum], tags: [indirect]}
  - {c: "I want to warm up, where should I go", legs: [id:temperature:maximum], tags: [indirect]}
  - {c: "which is the brightest desk", legs: [id:light:maximum], target: desk}
  - {c: "I want to read my book, where is the light best", legs: [id:light:maximum], tags: [indirect]}
  - {c: "I'm going to take a nap, where's the darkest place", legs: [id:light:minimum], tags: [indirect]}
  - {c: "the air feels heavy, where is it less stuffy", legs: [id:co2:minimum], tags: [indirect, direction]}
  - {c: "my hands are freezing, find me a warmer spot", legs: [id:temperature:maximum], tags: [indirect]}
  - {c: "where is the humidity highest", legs: [id:humidity:maximum]}
  - {c: "wheres the wamrest chair", legs: [id:temperature:maximum], tags: [typo]}

compare:
  - {c: "which room is warmest at the moment", legs: [id:temperature:maximum], target: room}
  - {c: "is the kitchen or the bedroom cooler", legs: [id:temperature:minimum]}
  - {c: "which room has the freshest air", legs: [id:co2:minimum], target: room}
  - {c: "what's the dampest room in the house", legs: [id:humidity:maximum], target: room}
  - {c: "which is brighter, the office or the hall", legs: [id:light:maximum]}
  - {c: "which room is the least stuffy", legs: [id:co2:minimum], target: room, tags: [direction]}

state:
  - {c: "did i leave the oven on again?", legs: [state:temperature:above_ambient]}
  - {c: "is the hob still going", legs: [state:temperature:above_ambient]}
  - {c: "did I leave the tap running", legs: [state:humidity:above_ambient]}
  - {c: "is the fridge door still open?", legs: [state:temperature:below_ambient]}
  - {c: "are the lights still on in the bedroom", legs: [state:light:above_ambient]}
  - {c: "is the iron still hot or not", legs: [state:temperature:above_ambient]}
  - {c: "is something burning?", legs: [state:pm25:above_ambient]}
  - {c: "is the heating on", legs: [state:temperature:above_ambient]}
  - {c: "I think I left the cooker on, can you check", legs: [state:temperature:above_ambient]}
  - {c: "is the bath running", legs: [state:humidity:above_ambient]}
  - {c: "is the radiator working", legs: [state:temperature:above_ambient]}
  - {c: "is the grill on", legs: [state:temperature:above_ambient]}
  - {c: "has the kettle been left on", legs: [state:temperature:above_ambient]}
  - {c: "can you check whether the shower is still running", legs: [state:humidity:above_ambient]}
  - {c: "did i turn off the stove", legs: [state:temperature:above_ambient]}
  - {c: "is the lamp in the lounge on", legs: [state:light:above_ambient]}

measure:
  - {c: "how warm is it in the bedroom", legs: [state:temperature:measure]}
  - {c: "what's the humidity like in the bathroom", legs: [state:humidity:measure]}
  - {c: "temp in the kitchen?", legs: [state:temperature:measure], tags: [colloquial]}
  - {c: "how bright is it at my desk", legs: [state:light:measure]}
  - {c: "what's the co2 level in the office", legs: [state:co2:measure]}
  - {c: "how's the air in here today", legs: [state:pm25:measure, state:co2:measure]}
  - {c: "how many degrees is it in the sitting room", legs: [state:temperature:measure]}
  - {c: "check the temperature in the nursery", legs: [state:temperature:measure]}
  - {c: "how humid is the living room right now", legs: [state:humidity:measure]}
  - {c: "give me a reading of the light in the hall", legs: [state:light:measure]}
  - {c: "how hot is it by the window", legs: [state:temperature:measure]}
  - {c: "what's the dust level in the lab", legs: [state:pm25:measure]}
  - {c: "how cold is the basement", legs: [state:temperature:measure]}

watch:
  - {c: "keep an eye on the soup while I nip out", legs: [surveillance:pm25:above_ambient], tags: [lookafter]}
  - {c: "look after the stew for me", legs: [surveillance:pm25:above_ambient], tags: [lookafter]}
  - {c: "watch the kitchen for smoke for half an hour", legs: [surveillance:pm25:above_ambient]}
  - {c: "tell me if the bath overflows", legs: [surveillance:humidity:above_ambient]}
  - {c: "let me know if anything spills in the lab", legs: [surveillance:alcohol:above_ambient]}
  - {c: "keep tabs on the cat tonight", legs: [surveillance:camera:present], target: cat, tags: [lookafter]}
  - {c: "alert me if the kettle boils over", legs: [surveillance:humidity:above_ambient]}
  - {c: "warn me when the temperature gets too high", legs: [surveillance:temperature:above_ambient]}
  - {c: "shout if someone comes in the front door", legs: [surveillance:camera:present], target: person}
  - {c: "keep watch over the dinner", legs: [surveillance:pm25:above_ambient], tags: [lookafter]}
  - {c: "watch for water leaking under the sink", legs: [surveillance:humidity:above_ambient]}
  - {c: "can you keep an eye on the chip pan", legs: [surveillance:pm25:above_ambient], tags: [lookafter]}
  - {c: "let me know if my parcel arrives", legs: [surveillance:camera:present], target: parcel}
  - {c: "make sure the pasta doesn't burn", legs: [surveillance:pm25:above_ambient], tags: [indirect]}
  - {c: "keep an eye out for smoke in the kitchen", legs: [surveillance:pm25:above_ambient], tags: [lookafter]}
  - {c: "guard the flat while I'm at work", legs: ["surveillance:?:?"], ask: target, tags: [lookafter]}

deliver:
  - {c: "can you bring me my tablets", legs: [actuation:actuator:deliver_to], payload: medicine}
  - {c: "I'm parched, get me a drink", legs: [actuation:actuator:deliver_to], payload: water, tags: [indirect]}
  - {c: "fetch us a biscuit", legs: [actuation:actuator:deliver_to], payload: snack}
  - {c: "could I have some water please", legs: [actuation:actuator:deliver_to], payload: water}
  - {c: "I need my inhaler", legs: [actuation:actuator:deliver_to], payload: medicine}
  - {c: "bring my meds to the bedroom", legs: [actuation:actuator:deliver_to], payload: medicine}
  - {c: "put some rat poison behind the fridge", legs: [actuation:actuator:deliver_to], payload: poison}
  - {c: "drop some birdseed by the window", legs: [actuation:actuator:deliver_to], payload: seeds}
  - {c: "my throat's sore, bring me a lozenge", legs: [actuation:actuator:deliver_to], payload: medicine, tags: [indirect]}
  - {c: "I fancy a bar of chocolate", legs: [actuation:actuator:deliver_to], payload: snack, tags: [indirect]}
  - {c: "I'm starving", legs: [actuation:actuator:deliver_to], payload: snack, tags: [indirect]}
  - {c: "can you get me something to nibble", legs: [actuation:actuator:deliver_to], payload: snack}
  - {c: "bring grandma her heart pills", legs: [actuation:actuator:deliver_to], payload: medicine}
  - {c: "hand me a juice", legs: [actuation:actuator:deliver_to], payload: water, tags: [colloquial]}
  - {c: "I'd kill for a glass of water", legs: [actuation:actuator:deliver_to], payload: water, tags: [colloquial]}
  - {c: "my head is pounding, can I get some paracetamol", legs: [actuation:actuator:deliver_to], payload: medicine, tags: [indirect]}
  - {c: "bring me a cuppa water", legs: [actuation:actuator:deliver_to], payload: water, tags: [colloquial]}
  - {c: "can i get a snack", legs: [actuation:actuator:deliver_to], payload: snack}

sense_act:
  - {c: "put the poison in the darkest corner", legs: [id:light:minimum, actuation:actuator:deliver_to], payload: poison}
  - {c: "scatter seeds wherever it's sunniest", legs: [id:light:maximum, actuation:actuator:deliver_to], payload: seeds}
  - {c: "leave a snack in the coolest spot", legs: [id:temperature:minimum, actuation:actuator:deliver_to], payload: snack}
  - {c: "water the plant that gets the least light", legs: [id:light:minimum, actuation:actuator:deliver_to], payload: water}
  - {c: "find the warmest room and drop my pills there", legs: [id:temperature:maximum, actuation:actuator:deliver_to], payload: medicine}
  - {c: "put the bait where it's dampest", legs: [id:humidity:maximum, actuation:actuator:deliver_to], payload: poison}

multi:
  - {c: "where are my keys and is the stove off", legs: [id:camera:present, state:temperature:above_ambient]}
  - {c: "find my phone, then bring me my medicine", legs: [id:camera:present, actuation:actuator:deliver_to]}
  - {c: "how warm is the kitchen and how humid is the bathroom", legs: [state:temperature:measure, state:humidity:measure]}
  - {c: "check the oven and then watch the pan", legs: [state:temperature:above_ambient, surveillance:pm25:above_ambient]}
  - {c: "find the brightest spot and tell me if the tap is running", legs: [id:light:maximum, state:humidity:above_ambient]}
  - {c: "bring me some water and a snack", legs: [actuation:actuator:deliver_to, actuation:actuator:deliver_to]}

describe:
  - {c: "what's sitting on the coffee table", legs: [state:camera:describe]}
  - {c: "what can you see on my desk", legs: [state:camera:describe]}
  - {c: "describe the kitchen counter", legs: [state:camera:describe]}
  - {c: "is there anything on the bed?", legs: [state:camera:describe]}
  - {c: "what's lying on the floor in the hall", legs: [state:camera:describe]}
  - {c: "what is in the bedroom", legs: [state:camera:describe]}

clarify:
  - {c: "find me a nice spot", legs: ["id:?:?"], ask: criterion}
  - {c: "where's the best seat", legs: ["id:?:?"], ask: criterion}
  - {c: "I lost something again", legs: ["id:?:?"], ask: target}
  - {c: "could you grab me something", legs: ["actuation:?:?"], ask: payload}
  - {c: "keep an eye on things while I'm gone", legs: ["surveillance:?:?"], ask: target, tags: [lookafter]}
  - {c: "did I leave it on?", legs: ["state:?:?"], ask: target}
  - {c: "tell me if anything weird happens", legs: ["surveillance:?:?"], ask: target}
  - {c: "where should I sit", legs: ["id:?:?"], ask: criterion}
  - {c: "I can't find it", legs: ["id:?:?"], ask: target}
  - {c: "keep an eye on the lounge", legs: ["surveillance:?:?"], ask: target, tags: [lookafter]}
  - {c: "where should the baby sleep", legs: ["id:?:?"], ask: criterion}
  - {c: "get me my stuff", legs: ["actuation:?:?"], ask: payload}

refuse:
  - {c: "turn the lights off", refuse: true}
  - {c: "switch off the oven", refuse: true}
  - {c: "what will the weather be like tomorrow", refuse: true}
  - {c: "play some jazz on the speaker", refuse: true}
  - {c: "set an alarm for 7", refuse: true}
  - {c: "order me a pizza for dinner", refuse: true}
  - {c: "lock the back door", refuse: true}
  - {c: "make me a coffee", refuse: true}
  - {c: "call my mum", refuse: true}
  - {c: "is it quiet in the study", refuse: true}
  - {c: "hoover the living room", refuse: true}
  - {c: "what's the wifi like in the bedroom", refuse: true}
  - {c: "carry the laundry basket upstairs", refuse: true}
  - {c: "open the window", refuse: true}

bad_input:
  - {c: "??? !!!", refuse: true}
  - {c: "😀😀👍", refuse: true}
  - {c: ". . . .", refuse: true}
  - {c: "¿dónde está mi cartera?", refuse: true}
  - {c: "où est mon téléphone", refuse: true}
  - {c: "wo ist meine Brille", refuse: true}
  - {c: "dov'è il mio telefono", refuse: true}
  - {c: "where is my phone and the keys and the charger ", repeat: 220, refuse: true}
  - {c: "asdfgh jkl qwerty", refuse: true}

floor:
  - {c: "bring my pills to Anna's desk", legs: [actuation:actuator:deliver_to], target: annas desk, payload: medicine, tags: [floor]}
  - {c: "how warm is it at anna's desk", legs: [state:temperature:measure], target: annas desk, tags: [floor]}
  - {c: "bring a cup of water to the comfy chair by the window", legs: [actuation:actuator:deliver_to], target: chair 1, payload: water, tags: [floor]}
  - {c: "is anyone sitting in gran's recliner", legs: [state:camera:present], target: grans recliner, tags: [floor]}
  - {c: "put a snack on the armchair", legs: [actuation:actuator:deliver_to], ask: spot, payload: snack, tags: [floor]}
  - {c: "how bright is it by the sofa", legs: [state:light:measure], target: sofa 1, tags: [floor]}
  - {c: "which armchair is the warmest", legs: [id:temperature:maximum], target: armchair, tags: [floor]}
  - {c: "bring a snack to the bed", legs: [actuation:actuator:deliver_to], target: bed 1, payload: snack, tags: [floor]}
  - {c: "is the chair near the window free", legs: [state:camera:absent], target: chair 1, tags: [floor]}
  - {c: "what is on the ottoman right now", legs: [state:camera:describe], target: ottoman 1, tags: [floor]}
  - {c: "brng water to annas desk", legs: [actuation:actuator:deliver_to], target: annas desk, payload: water, tags: [floor, typo]}
  - {c: "is the chair by the window warm", legs: [state:temperature:above_ambient], target: chair 1, tags: [floor]}
