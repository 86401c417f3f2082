// flex_adc: streams the two flex contact-sensing modules to glassnav-contact over USB serial.
//
// Line protocol (docs/CONTACT.md): one line per sample, "<count0>,<count1>\r\n", raw ADC counts as decimal
// integers. glassnav-contact turns them into volts with --adc-bits and --vref, so set those to match
// ADC_BITS and your board's analog reference.
//
// Wiring, per module: 3.3 V -- flex sensor -- A0 (A1) -- 47 kΩ -- GND. Bending raises the flex sensor's
// resistance, so the voltage at A0 falls (glassnav-contact's default polarity "either" accepts both).

const int kPins[] = {A0, A1};       // module 0 (left), module 1 (right)
const int kModules = 2;
const unsigned long kPeriodUs = 1000;  // 1 kHz; lower it for slow links (see README.md)

#if defined(ARDUINO_ARCH_SAMD) || defined(ARDUINO_ARCH_RP2040) || defined(ESP32) || defined(ARDUINO_ARCH_SAM) || \
    defined(TEENSYDUINO)
#define ADC_BITS 12
#else
#define ADC_BITS 10  // AVR boards (Uno, Nano): 10-bit ADC; run glassnav-contact with --adc-bits 10 --vref 5
#endif

unsigned long next_us = 0;

void setup() {
  Serial.begin(115200);  // ignored by native-USB boards, which run at USB speed
#if ADC_BITS == 12 && !defined(ARDUINO_ARCH_AVR)
  analogReadResolution(12);
#endif
  next_us = micros();
}

void loop() {
  // Fixed-rate sampling; if the link is slower than the rate, Serial.print blocks and the rate drops
  // instead of lines being cut, which would cost samples (glassnav-contact skips partial lines).
  if ((long)(micros() - next_us) < 0) return;
  next_us += kPeriodUs;
  for (int m = 0; m < kModules; ++m) {
    if (m > 0) Serial.print(',');
    Serial.print(analogRead(kPins[m]));
  }
  Serial.print("\r\n");
}
